//! The baked light billboards stand in: after the bake, each instance of a lit set reads the
//! lightmap texel under it (a ray straight down from its position), as the renderer reads
//! that texel; a cylindrical one (a tree) the mean of the texels under its foot and four points
//! half its width round it. Smoke in a dark corner is dark; a tree on a sunlit lawn is sunlit.

use crate::bvh::Ray;
use crate::geometry::SceneGeometry;
use crate::integrator::baked_irradiance;
use glam::Vec3;
use lumel_scene::{Orientation, Scene};

/// Fills `light` of every instance of every lit set of `scene` (a baked scene: materials
/// point at their pages); `None` where nothing lightmapped lies below.
pub fn light_billboards(scene: &mut Scene) {
    if !scene.billboards.iter().any(|s| s.lit && !s.instances.is_empty()) {
        return;
    }
    let lights: Vec<Vec<Option<Vec3>>> = {
        let geo = SceneGeometry::new(scene, 1e-5);
        scene
            .billboards
            .iter()
            .map(|set| {
                let ring = matches!(set.orientation, Orientation::Cylindrical(_));
                set.instances
                    .iter()
                    .map(|b| match (set.lit, ring) {
                        (false, _) => None,
                        (true, false) => below(&geo, b.position),
                        // A tree is lit by the ground round its foot, not by its own shadow.
                        (true, true) => around(&geo, b.position, b.size.x * 0.5),
                    })
                    .collect()
            })
            .collect()
    };
    for (set, light) in scene.billboards.iter_mut().zip(lights) {
        for (b, l) in set.instances.iter_mut().zip(light) {
            b.light = l;
        }
    }
}

/// The mean of [`below`] at `p` and at four points `r` from it (north, south, east, west).
fn around(geo: &SceneGeometry, p: Vec3, r: f32) -> Option<Vec3> {
    let offsets = [Vec3::ZERO, Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z];
    let found: Vec<Vec3> = offsets.iter().filter_map(|d| below(geo, p + *d * r)).collect();
    (!found.is_empty()).then(|| found.iter().sum::<Vec3>() / found.len() as f32)
}

/// The irradiance of the lightmapped surface straight below `p` (a few centimetres of
/// slack above it, for billboards standing on the ground).
fn below(geo: &SceneGeometry, p: Vec3) -> Option<Vec3> {
    let lift = geo.eps * 100.0;
    let ray = Ray { origin: p + Vec3::Y * lift, dir: Vec3::NEG_Y, tmax: geo.far };
    let hit = geo.intersect(&ray)?;
    baked_irradiance(geo.scene, hit.mesh, hit.triangle, hit.bary)
}
