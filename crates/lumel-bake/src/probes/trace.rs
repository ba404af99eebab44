//! One probe: its rays, the radiance each brings back, the lights it sees, its SH projection,
//! its visibility map, and moving it out of geometry it was placed in.

use super::settings::ProbeSettings;
use crate::bvh::Ray;
use crate::geometry::SceneGeometry;
use crate::integrator::baked_irradiance;
use crate::integrator::lights::{light_sample, DirectLight};
use crate::integrator::sampling::TexelSampler;
use glam::Vec3;
use lumel_scene::light_probes::{octahedral_texel_direction, sh_basis, SH_COSINE};
use lumel_scene::{Light, LightKind, Sky};
use std::f32::consts::PI;

/// Share of back-face hits above which a probe is inside geometry (DDGI's threshold).
const INSIDE: f32 = 0.25;

/// Tries at moving a probe out of geometry.
const MOVES: u32 = 3;

/// Sampler pages of probe samples (apart from every lightmap page's).
const PROBE_PAGE: u32 = u32::MAX - 7;

pub struct Tracer<'a> {
    geo: &'a SceneGeometry<'a>,
    direct: &'a DirectLight<'a>,
    /// The ray directions (spherical Fibonacci).
    dirs: Vec<Vec3>,
    /// Per visibility texel, the rays in its cosine lobe and their weights (the rest weigh
    /// under 1e-4 of the lobe's peak), normalised to sum to 1.
    lobes: Vec<Vec<(u32, f32)>>,
    /// Lights baked into the probes (not drawn at run time).
    lights: Vec<&'a Light>,
    /// Some lights are drawn at run time: the pages lack their direct light, which a ray's
    /// hit adds back for its bounce.
    runtime: bool,
    emissive: bool,
    light_samples: u32,
}

/// A baked probe before it joins the set.
pub struct Baked {
    pub position: Vec3,
    pub sh: [Vec3; 9],
    pub valid: bool,
    pub moved: bool,
    pub visibility: Vec<[f32; 2]>,
    pub rays: u64,
}

/// What one placement's rays found.
struct Rays {
    radiance: Vec<Vec3>,
    distance: Vec<f32>,
    /// The nearest back face: (direction, distance).
    nearest_back: Option<(Vec3, f32)>,
    backs: u32,
}

impl<'a> Tracer<'a> {
    pub fn new(
        geo: &'a SceneGeometry<'a>,
        direct: &'a DirectLight<'a>,
        settings: &ProbeSettings,
        emissive: bool,
    ) -> Self {
        let n = settings.rays.max(1);
        let golden = PI * (3.0 - 5f32.sqrt());
        let dirs: Vec<Vec3> = (0..n)
            .map(|i| {
                let z = 1.0 - (2 * i + 1) as f32 / n as f32;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = golden * i as f32;
                Vec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
        let r = settings.resolution.max(1);
        let lobes = (0..(r * r) as usize).map(|i| lobe(octahedral_texel_direction(i, r), r, &dirs)).collect();
        let scene = geo.scene;
        Self {
            geo,
            direct,
            dirs,
            lobes,
            lights: scene.lights.iter().filter(|l| l.runtime.is_none()).collect(),
            runtime: scene.lights.iter().any(|l| l.runtime.is_some()),
            emissive,
            light_samples: settings.light_samples.max(1),
        }
    }

    /// Bakes probe `index` placed at `at`; distances are clamped to `reach`.
    pub fn bake(&self, index: u32, at: Vec3, reach: f32) -> Baked {
        let sampler = TexelSampler::new(PROBE_PAGE, index, 0, 0);
        let mut position = at;
        let mut rays = 0u64;
        let mut found = self.cast(position, reach, &sampler);
        rays += self.dirs.len() as u64;
        let mut valid = (found.backs as f32) <= INSIDE * self.dirs.len() as f32;
        let mut moved = false;
        for _ in 0..MOVES {
            if valid {
                break;
            }
            // Out through the nearest back face, a little past it; never further than half
            // the reach (a probe moved into the next cell's room helps nobody).
            let Some((dir, t)) = found.nearest_back else { break };
            let next = position + dir * (t + (0.05 * reach).max(self.geo.eps * 100.0));
            if next.distance(at) > 0.5 * reach {
                break;
            }
            position = next;
            moved = true;
            found = self.cast(position, reach, &sampler);
            rays += self.dirs.len() as u64;
            valid = (found.backs as f32) <= INSIDE * self.dirs.len() as f32;
        }
        if !valid {
            position = at;
        }
        let (sh, light_rays) = self.project(position, &found, &sampler);
        rays += light_rays;
        let visibility = self.visibility(&found.distance);
        Baked { position, sh, valid, moved, visibility, rays }
    }

    /// Casts every ray from `p`.
    fn cast(&self, p: Vec3, reach: f32, sampler: &TexelSampler) -> Rays {
        let mut out = Rays {
            radiance: Vec::with_capacity(self.dirs.len()),
            distance: Vec::new(),
            nearest_back: None,
            backs: 0,
        };
        out.distance.reserve(self.dirs.len());
        let n = self.dirs.len() as u32;
        for (i, &dir) in self.dirs.iter().enumerate() {
            let ray = Ray { origin: p, dir, tmax: self.geo.far };
            let (radiance, t) = match self.geo.intersect(&ray) {
                None => (self.sky(dir), reach),
                Some(hit) => {
                    let scene = self.geo.scene;
                    let two_sided = scene.materials[scene.meshes[hit.mesh].material].double_sided;
                    if hit.back && !two_sided {
                        out.backs += 1;
                        if out.nearest_back.is_none_or(|(_, t)| hit.t < t) {
                            out.nearest_back = Some((dir, hit.t));
                        }
                        // DDGI shortens back-face hits so the probe reads as walled in.
                        (Vec3::ZERO, (hit.t * 0.2).min(reach))
                    } else {
                        (self.leaving(&hit, sampler, i as u32, n), hit.t.min(reach))
                    }
                }
            };
            out.radiance.push(radiance);
            out.distance.push(t);
        }
        out
    }

    /// Radiance leaving a hit towards the probe: emission plus ρ·E/π, E the baked texel (and
    /// the runtime lights' direct light the pages leave out), or where the surface has no
    /// page, its direct light.
    fn leaving(&self, hit: &crate::geometry::SurfaceHit, sampler: &TexelSampler, i: u32, n: u32) -> Vec3 {
        let shading = &self.geo.shading;
        let albedo = shading.albedo(hit.mesh, hit.triangle, hit.bary);
        let mut e = match baked_irradiance(self.geo.scene, hit.mesh, hit.triangle, hit.bary) {
            Some(e) => e,
            None => self.direct.sample(&hit.point, sampler, i, n).irradiance,
        };
        if self.runtime
            && self.geo.scene.materials[self.geo.scene.meshes[hit.mesh].material].lightmap.is_some()
        {
            e += self.direct.sample(&hit.point, sampler, i, n).runtime;
        }
        let emitted =
            if self.emissive { shading.emission(hit.mesh, hit.triangle, hit.bary) } else { Vec3::ZERO };
        emitted + albedo * e / PI
    }

    fn sky(&self, dir: Vec3) -> Vec3 {
        match &self.geo.scene.sky {
            Some(Sky::Uniform(l)) => *l,
            Some(Sky::Map(map)) => map.radiance(dir),
            None => Vec3::ZERO,
        }
    }

    /// Irradiance SH coefficients at `p` from the rays' radiance and the lights seen from `p`;
    /// with the shadow rays cast.
    fn project(&self, p: Vec3, found: &Rays, sampler: &TexelSampler) -> ([Vec3; 9], u64) {
        let mut l = [Vec3::ZERO; 9];
        let w = 4.0 * PI / self.dirs.len() as f32;
        for (dir, radiance) in self.dirs.iter().zip(&found.radiance) {
            for (c, y) in l.iter_mut().zip(sh_basis(*dir)) {
                *c += *radiance * (y * w);
            }
        }
        let mut rays = 0;
        for (k, light) in self.lights.iter().enumerate() {
            let delta = match light.kind {
                LightKind::Directional | LightKind::Point | LightKind::Spot { .. } => light.radius <= 0.0,
                LightKind::Rect { .. } | LightKind::Disk { .. } => false,
            };
            let n = if delta { 1 } else { self.light_samples };
            for s in 0..n {
                let u = sampler.get2(16 + k as u32, s, n);
                let Some((dir, dist, e)) = light_sample(light, p, u, |_| Some(1.0)) else { continue };
                rays += 1;
                let tmax = (dist - 2.0 * self.geo.eps).max(0.0);
                let seen = e * self.geo.transmittance(&Ray { origin: p, dir, tmax }) / n as f32;
                for (c, y) in l.iter_mut().zip(sh_basis(dir)) {
                    *c += seen * y;
                }
            }
        }
        (std::array::from_fn(|k| l[k] * SH_COSINE[k]), rays)
    }

    /// Per visibility texel, the cosine-lobe means of the distance and its square.
    fn visibility(&self, distance: &[f32]) -> Vec<[f32; 2]> {
        self.lobes
            .iter()
            .map(|lobe| {
                lobe.iter().fold([0.0, 0.0], |[m, m2], &(k, w)| {
                    let r = distance[k as usize];
                    [m + w * r, m2 + w * r * r]
                })
            })
            .collect()
    }
}

/// The rays of `dirs` in the cosine lobe about texel direction `t` of a `resolution`² map,
/// weighted: cos^k with a lobe about a texel wide (DDGI's k = 50 at 8 × 8 texels and below),
/// the nearest ray alone if none falls in it.
fn lobe(t: Vec3, resolution: u32, dirs: &[Vec3]) -> Vec<(u32, f32)> {
    let k = (0.44 * (resolution * resolution) as f32).max(50.0) as i32;
    let mut lobe: Vec<(u32, f32)> = dirs
        .iter()
        .enumerate()
        .filter_map(|(i, d)| {
            let w = t.dot(*d).max(0.0).powi(k);
            (w > 1e-4).then_some((i as u32, w))
        })
        .collect();
    if lobe.is_empty() {
        let nearest = (0..dirs.len()).max_by(|&a, &b| t.dot(dirs[a]).total_cmp(&t.dot(dirs[b]))).unwrap_or(0);
        lobe.push((nearest as u32, 1.0));
    }
    let total: f32 = lobe.iter().map(|(_, w)| w).sum();
    lobe.iter_mut().for_each(|(_, w)| *w /= total);
    lobe
}
