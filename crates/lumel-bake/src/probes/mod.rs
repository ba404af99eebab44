//! Irradiance probes: baked light for what the lightmaps do not light ([`lumel_scene::light_probes`]).
//!
//! Probes are baked last, from the finished pages, the way Godot bakes its probes from its
//! lightmaps: each probe casts a fixed spherical Fibonacci set of rays; a ray that meets a
//! lightmapped surface brings that surface's radiance ρ·E/π (E its baked texel, so every
//! bounce the lightmaps hold, and the surface's emission); a ray that escapes brings the sky.
//! Lights come by next-event estimation from the probe itself. A probe so gets the same light,
//! sky, emission and bounces as the surfaces round it, and the same bytes whatever the thread
//! count or the way the pages were baked (whole, sharded, resumed).
//!
//! Lights drawn at run time (mixed lighting, [`lumel_scene::Light::runtime`]) are left out of a
//! probe's direct light, as they are out of the pages: the runtime adds them. Their bounce off
//! the surfaces is kept.
//!
//! ```
//! use glam::Vec3;
//! use lumel_bake::probes::bake_probes;
//! use lumel_bake::ProbeSettings;
//! use lumel_scene::{ProbePoint, Scene, Sky};
//!
//! // One probe under an open sky of radiance 1 cd/m²: E = π lux for every normal.
//! let probe = ProbePoint { name: "p".into(), position: Vec3::ZERO };
//! let scene = Scene { sky: Some(Sky::Uniform(Vec3::ONE)), probe_points: vec![probe], ..Default::default() };
//! let (probes, report) = bake_probes(&scene, 0, &ProbeSettings::default(), 1e-4, true);
//! assert_eq!((report.probes, report.invalid), (1, 0));
//! assert!((probes.irradiance(0, Vec3::Y).x - std::f32::consts::PI).abs() < 0.01);
//! assert!((probes.sample(Vec3::ONE, Vec3::NEG_X).unwrap().x - std::f32::consts::PI).abs() < 0.01);
//! ```

pub mod placement;
mod settings;
mod trace;

pub use placement::grids;
pub use settings::{ProbeSettings, DEFAULT_SPACING};

use crate::geometry::SceneGeometry;
use crate::integrator::lights::DirectLight;
use lumel_scene::{LightProbe, LightProbes, Scene};
use rayon::prelude::*;
use std::time::Instant;
use trace::Tracer;

/// Figures of a probe bake.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ProbeReport {
    /// Probes baked.
    pub probes: usize,
    /// Probes found inside geometry and moved out of it.
    pub moved: usize,
    /// Probes inside geometry that could not be moved out (never read).
    pub invalid: usize,
    /// Rays cast.
    pub rays: u64,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// Bakes the probes of `scene`, a baked scene (materials point at their pages) whose first
/// `still` meshes do not move; `relative_eps` and `emissive` as the bake's settings.
pub fn bake_probes(
    scene: &Scene,
    still: usize,
    settings: &ProbeSettings,
    relative_eps: f32,
    emissive: bool,
) -> (LightProbes, ProbeReport) {
    let start = Instant::now();
    let geo = SceneGeometry::of_first(scene, relative_eps, still);
    let bounds = still_bounds(scene, still);
    let grids = grids(&scene.probe_volumes, scene.probe_points.is_empty(), bounds, settings);
    let mut sites: Vec<(glam::Vec3, f32)> = Vec::new();
    for g in &grids {
        let cell = g.cell();
        let reach = 1.5 * cell.length();
        for z in 0..g.counts.z {
            for y in 0..g.counts.y {
                for x in 0..g.counts.x {
                    sites.push((g.point(glam::UVec3::new(x, y, z)), reach.max(geo.eps * 100.0)));
                }
            }
        }
    }
    let first_point = sites.len();
    let point_reach = 1.5 * settings.spacing.unwrap_or(DEFAULT_SPACING) * 3f32.sqrt();
    sites.extend(scene.probe_points.iter().map(|p| (p.position, point_reach)));
    let direct = DirectLight::new(&geo, emissive);
    let tracer = Tracer::new(&geo, &direct, settings, emissive);
    let baked: Vec<_> =
        sites.par_iter().enumerate().map(|(i, &(p, reach))| tracer.bake(i as u32, p, reach)).collect();
    let texels = (settings.resolution * settings.resolution) as usize;
    let mut probes = LightProbes {
        grids,
        first_point,
        resolution: settings.resolution,
        probes: Vec::with_capacity(baked.len()),
        visibility: Vec::with_capacity(baked.len() * texels),
    };
    let mut report = ProbeReport { probes: baked.len(), ..Default::default() };
    for b in baked {
        report.rays += b.rays;
        report.moved += usize::from(b.moved && b.valid);
        report.invalid += usize::from(!b.valid);
        probes.probes.push(LightProbe { position: b.position, sh: b.sh, valid: b.valid });
        probes.visibility.extend(b.visibility);
    }
    report.seconds = start.elapsed().as_secs_f64();
    (probes, report)
}

/// Bounds of the first `still` meshes.
fn still_bounds(scene: &Scene, still: usize) -> Option<(glam::Vec3, glam::Vec3)> {
    let mut it =
        scene.meshes[..still.min(scene.meshes.len())].iter().flat_map(|m| m.positions.iter().copied());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
}

/// The baked irradiance of the first lightmapped surface the ray from `origin` along unit
/// `dir` meets in a baked scene, as the renderer reads it; `None` when it meets none.
pub fn page_irradiance(scene: &Scene, origin: glam::Vec3, dir: glam::Vec3) -> Option<glam::Vec3> {
    let geo = SceneGeometry::new(scene, 1e-5);
    let hit = geo.intersect(&crate::bvh::Ray { origin, dir, tmax: geo.far })?;
    crate::integrator::baked_irradiance(scene, hit.mesh, hit.triangle, hit.bary)
}
