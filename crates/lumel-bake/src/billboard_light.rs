//! The baked light billboards stand in: after the bake, each instance of a lit set reads the
//! lightmap texel under it (a ray straight down from its position), as the renderer reads
//! that texel. Smoke in a dark corner is dark; a tree on a sunlit lawn is sunlit.

use crate::bvh::Ray;
use crate::geometry::SceneGeometry;
use crate::integrator::sample_page;
use glam::{Vec2, Vec3};
use lumel_scene::Scene;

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
                set.instances.iter().map(|b| if set.lit { below(&geo, b.position) } else { None }).collect()
            })
            .collect()
    };
    for (set, light) in scene.billboards.iter_mut().zip(lights) {
        for (b, l) in set.instances.iter_mut().zip(light) {
            b.light = l;
        }
    }
}

/// The irradiance of the lightmapped surface straight below `p` (a few centimetres of
/// slack above it, for billboards standing on the ground).
fn below(geo: &SceneGeometry, p: Vec3) -> Option<Vec3> {
    let lift = geo.eps * 100.0;
    let ray = Ray { origin: p + Vec3::Y * lift, dir: Vec3::NEG_Y, tmax: geo.far };
    let hit = geo.intersect(&ray)?;
    let scene = geo.scene;
    let m = &scene.meshes[hit.mesh];
    let lm = scene.materials[m.material].lightmap?;
    let uv1 = m.uv1.as_deref()?;
    let page = scene.lightmaps.get(lm.page)?;
    let uv: Vec2 = (0..3).map(|c| uv1[m.indices[3 * hit.triangle + c] as usize] * hit.bary[c]).sum();
    Some(sample_page(page, uv * Vec2::new(page.width as f32, page.height as f32)) * lm.intensity)
}
