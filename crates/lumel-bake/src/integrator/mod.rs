//! The lightmap integrator. Pass 0 estimates, per texel, direct irradiance from every light
//! (stratified over points within the texel, so shadow edges are anti-aliased), the AO channel
//! and whether the texel's point lies inside geometry. Pass 1, the final gather, adds every
//! bounce of diffuse interreflection: cosine-distributed rays from points in the texel, and
//! at each hit y the radiance ρ(y)·(E_direct(y) + I(y))/π, with E_direct read from pass 0's
//! pages and I, the bounces after the first, from the coarse [`cache::IndirectCache`]:
//!
//!   E = E_direct + ∫ ρ(y) (E_direct(y) + I(y))/π cos θ dω,
//!
//! the Neumann series of diffuse light transport, summed until a bounce adds less than
//! [`cache::TOLERANCE`] of the light or `bounces` terms are in (energy conserving for ρ ≤ 1).
//! Emission reaches texels only through E_direct (emissive triangles are sampled as lights),
//! so no light is counted twice. Samples come from a hash of (page, texel, pass): the bytes do
//! not depend on threads or tile order.

pub mod cache;
mod gather;
pub mod junctions;
pub mod lights;
mod polygon;
pub mod sampling;
pub mod sky;

use crate::bvh::Ray;
use crate::geometry::SceneGeometry;
use crate::surface::SurfacePoint;
use glam::{Vec2, Vec3, Vec4};
use lights::DirectLight;
use lumel_atlas::layout::Ownership;
use lumel_atlas::{Atlas, Page};
use lumel_scene::color::luminance;
use lumel_scene::{Lightmap, LightmapFilter};
use sampling::{cosine_hemisphere, TexelSampler};

/// Ambient occlusion as a separate channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoSettings {
    /// Occluders farther than this (metres) do not count.
    pub distance: f32,
    /// 1 is the physical value; 0 turns occlusion off; in between blends towards open.
    pub strength: f32,
    /// Rays per texel.
    pub samples: u32,
}

impl Default for AoSettings {
    fn default() -> Self {
        Self { distance: 1.0, strength: 1.0, samples: 64 }
    }
}

/// Sample counts of one texel: `min` per round; rounds continue while the standard error of
/// the texel's mean is over `target` of the mean, up to `max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Samples {
    /// Samples of each round (at least 1).
    pub min: u32,
    /// Most samples a texel takes.
    pub max: u32,
    /// Relative standard error to reach (0 stops after the first round).
    pub target: f32,
}

/// What one pass produced for one texel.
#[derive(Clone, Copy, Debug, Default)]
pub struct TexelResult {
    /// Irradiance E in lux, linear RGB.
    pub irradiance: Vec3,
    /// Variance of the irradiance estimate (luminance).
    pub variance: f32,
    /// Ambient occlusion: the unoccluded share of the cosine-weighted hemisphere, in [0, 1].
    pub ao: f32,
    /// Variance of the AO estimate.
    pub ao_variance: f32,
    /// False when the texel's point lies inside geometry: filled from its neighbours.
    pub valid: bool,
    /// Directions of the contributions, mean per sample: xyz Σ luminance · unit direction
    /// towards the light, w Σ luminance (directional lightmaps).
    pub direction: Vec4,
    /// The texel centre's shading normal (a direction for texels no light reaches).
    pub normal: Vec3,
    /// The part of the direct irradiance from runtime lights ([`lumel_scene::Light::runtime`]):
    /// drawn at run time, so taken out of the stored page.
    pub runtime: Vec3,
    /// Per shadowmask channel, the runtime light's visibility over the texel's samples (1
    /// where it sends no light).
    pub shadowmask: Vec4,
    /// Rays cast for the texel in this pass.
    pub rays: u32,
    /// Samples taken (points for direct light, rays for a bounce).
    pub samples: u32,
}

pub struct Integrator<'a> {
    pub atlas: &'a Atlas,
    pub geo: &'a SceneGeometry<'a>,
    pub direct: DirectLight<'a>,
    pub direct_samples: Samples,
    pub indirect_samples: Samples,
    pub ao: Option<AoSettings>,
    /// Rays from each texel's centre that decide whether it lies inside geometry.
    pub leak_probes: u32,
}

/// Running mean and variance of a texel's samples.
#[derive(Default)]
struct Accumulator {
    sum: Vec3,
    directions: Vec4,
    sum_lum2: f64,
    n: u32,
}

impl Accumulator {
    fn add(&mut self, v: Vec3) {
        self.sum += v;
        self.sum_lum2 += (luminance(v) as f64).powi(2);
        self.n += 1;
    }

    fn mean_directions(&self) -> Vec4 {
        if self.n == 0 {
            Vec4::ZERO
        } else {
            self.directions / self.n as f32
        }
    }

    fn mean(&self) -> Vec3 {
        if self.n == 0 {
            Vec3::ZERO
        } else {
            self.sum / self.n as f32
        }
    }

    /// Variance of the mean.
    fn variance(&self) -> f32 {
        if self.n < 2 {
            return 0.0;
        }
        let n = self.n as f64;
        let m = luminance(self.mean()) as f64;
        ((self.sum_lum2 / n - m * m).max(0.0) / (n - 1.0)) as f32
    }

    /// Whether the relative standard error of the mean is within `s.target`. A run of zero
    /// samples is never converged before `s.max`: its sample variance says nothing (a texel that
    /// sees a third of the sky has all of four rays blocked one time in five).
    fn converged(&self, s: &Samples) -> bool {
        let m = luminance(self.mean());
        self.n >= s.max || s.target <= 0.0 || (m > 0.0 && self.variance().sqrt() <= s.target * m)
    }
}

impl<'a> Integrator<'a> {
    fn surface(&self, page: &Page, x: u32, y: u32, offset: Vec2) -> Option<SurfacePoint> {
        let sample = page.sample_at(x, y, offset)?;
        Some(SurfacePoint::at(&self.atlas.scene.meshes[page.batch], &sample))
    }

    /// A point of the texel at `offset`, if the texel's centre sees it: a point on the far
    /// side of a wall standing on the texel belongs to another room and is not sampled. A
    /// `clean` texel (no geometry cuts it, [`junctions::Junctions::clean`]) needs no test.
    fn texel_point(
        &self,
        page: &Page,
        (x, y): (u32, u32),
        centre: &SurfacePoint,
        offset: Vec2,
        clean: bool,
    ) -> Option<SurfacePoint> {
        let sp = self.surface(page, x, y, offset)?;
        let d = sp.position - centre.position;
        let len = d.length();
        if clean || len <= 4.0 * self.geo.eps {
            return Some(sp);
        }
        let lift = centre.geometric_normal * self.geo.eps;
        let origin = centre.position + lift;
        let ray = Ray { origin, dir: (sp.position + lift - origin) / len, tmax: len };
        (self.geo.transmittance(&ray).max_element() > 0.0).then_some(sp)
    }

    /// Pass 0 for texel (x, y) of page `pi`: direct light, AO, inside-geometry test.
    pub fn direct_texel(&self, pi: usize, x: u32, y: u32) -> Option<TexelResult> {
        let page = &self.atlas.pages[pi];
        let centre = self.surface(page, x, y, Vec2::splat(0.5))?;
        let s = TexelSampler::new(pi as u32, x, y, 0);
        let mut probes = 0;
        let valid = self.outside(&centre, &s, &mut probes);
        let mut out = TexelResult { valid, rays: probes, normal: centre.normal, ..Default::default() };
        if !valid {
            // Inside geometry: its neighbours' values fill it after the pass; its own are unread.
            return Some(out);
        }
        let mut acc = Accumulator::default();
        let mut mixed = lights::MixedSums::default();
        let mut ratio = lights::RatioSums::default();
        let n = self.direct_samples.min.max(1);
        let points = s.dimension(0, n);
        let mut i = 0;
        loop {
            for _ in 0..n {
                // One point per texel (the paper's bake) is the texel's centre.
                let offset = if self.direct_samples.max <= 1 { Vec2::splat(0.5) } else { points.get(i) };
                let sp = self.texel_point(page, (x, y), &centre, offset, false);
                i += 1;
                out.rays += 1;
                let Some(sp) = sp else { continue };
                let d = self.direct.sample(&sp, &s, i - 1, n);
                mixed.add(&d);
                ratio.add(&d.ratio);
                acc.add(d.irradiance);
                acc.directions += d.directions;
                out.rays += d.rays;
            }
            if acc.n == 0 && i >= self.direct_samples.max.max(n) {
                let d = self.direct.sample(&centre, &s, 0, 1);
                mixed.add(&d);
                ratio.add(&d.ratio);
                acc.add(d.irradiance);
                acc.directions += d.directions;
            }
            if acc.converged(&self.direct_samples) || i >= self.direct_samples.max.max(n) {
                break;
            }
        }
        if let Some(ao) = &self.ao {
            (out.ao, out.ao_variance) = self.occlusion(page, x, y, &s, ao, &mut out.rays);
        }
        out.irradiance = acc.mean() + ratio.correction(acc.n);
        out.variance = acc.variance();
        out.direction = acc.mean_directions();
        out.samples = acc.n;
        (out.runtime, out.shadowmask) = mixed.finish(acc.n);
        Some(out)
    }

    /// Whether the point is outside geometry: at most half of the probe rays meet the back of
    /// a single-sided surface first (from inside a wall or a closed object, they all do).
    fn outside(&self, sp: &SurfacePoint, s: &TexelSampler, rays: &mut u32) -> bool {
        let n = self.leak_probes;
        let mut back = 0;
        let directions = s.dimension(2, n);
        for i in 0..n {
            let dir = cosine_hemisphere(sp.normal, directions.get(i));
            let ray = Ray { origin: sp.ray_origin(dir, self.geo.eps), dir, tmax: self.geo.far };
            if let Some(hit) = self.geo.intersect(&ray) {
                back += (hit.back && !self.double_sided(hit.mesh)) as u32;
            }
        }
        *rays += n;
        2 * back <= n
    }

    fn double_sided(&self, mesh: usize) -> bool {
        let m = &self.atlas.scene.meshes[mesh];
        self.atlas.scene.materials[m.material].double_sided
    }

    /// Cosine-weighted fraction of directions open to `ao.distance`, blended by its strength,
    /// and its variance.
    fn occlusion(
        &self,
        page: &Page,
        x: u32,
        y: u32,
        s: &TexelSampler,
        ao: &AoSettings,
        rays: &mut u32,
    ) -> (f32, f32) {
        let n = ao.samples.max(1);
        let mut open = 0;
        let mut cast = 0;
        for i in 0..n {
            let Some(sp) = self.surface(page, x, y, s.get2(3, i, n)) else { continue };
            let dir = cosine_hemisphere(sp.normal, s.get2(4, i, n));
            cast += 1;
            if sp.geometric_normal.dot(dir) <= 0.0 {
                continue;
            }
            let ray = Ray { origin: sp.ray_origin(dir, self.geo.eps), dir, tmax: ao.distance };
            open += (self.geo.transmittance(&ray).max_element() > 0.5) as u32;
        }
        *rays += cast;
        let visible = open as f32 / cast.max(1) as f32;
        // Binomial variance of the mean, scaled as the value is.
        let variance = visible * (1.0 - visible) / (cast.max(2) - 1) as f32 * ao.strength * ao.strength;
        (1.0 - ao.strength * (1.0 - visible), variance)
    }

    /// The albedo at a gather ray's hit, averaged over the ray's share of the hemisphere (a
    /// cone of 2π/n sr for n rays) where it lands.
    fn hit_albedo(&self, hit: &crate::geometry::SurfaceHit, dir: Vec3, n: u32) -> Vec3 {
        let cos = hit.point.geometric_normal.dot(-dir).abs().max(0.05);
        let width = hit.t * (std::f32::consts::TAU / n as f32).sqrt() / cos;
        self.geo.shading.albedo_footprint(hit.mesh, hit.triangle, hit.bary, width)
    }

    /// The page and texel-space point a point of a batch triangle is lightmapped at.
    fn lightmap_point(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Option<(usize, Vec2)> {
        let m = &self.atlas.scene.meshes[mesh];
        let lm = self.atlas.scene.materials[m.material].lightmap?;
        let uv1 = m.uv1.as_deref()?;
        let page = &self.atlas.pages[lm.page];
        let uv: Vec2 = (0..3).map(|c| uv1[m.indices[3 * triangle + c] as usize] * bary[c]).sum();
        Some((lm.page, uv * Vec2::new(page.width as f32, page.height as f32)))
    }
}

/// The baked irradiance at barycentrics `bary` of triangle `triangle` of mesh `mesh` of a baked
/// scene (materials point at their pages), as the renderer reads it; `None` off the pages.
pub fn baked_irradiance(
    scene: &lumel_scene::Scene,
    mesh: usize,
    triangle: usize,
    bary: [f32; 3],
) -> Option<Vec3> {
    let m = &scene.meshes[mesh];
    let lm = scene.materials[m.material].lightmap?;
    let uv1 = m.uv1.as_deref()?;
    let page = scene.lightmaps.get(lm.page)?;
    let uv: Vec2 = (0..3).map(|c| uv1[m.indices[3 * triangle + c] as usize] * bary[c]).sum();
    Some(sample_page(page, uv * Vec2::new(page.width as f32, page.height as f32)) * lm.intensity)
}

/// Bilinear or nearest read of a page at texel-space point `p`, as the renderer samples it.
pub fn sample_page(lm: &Lightmap, p: Vec2) -> Vec3 {
    let at = |x: i32, y: i32| {
        let x = x.clamp(0, lm.width as i32 - 1) as u32;
        let y = y.clamp(0, lm.height as i32 - 1) as u32;
        Vec3::from(lm.get(x, y))
    };
    match lm.filter {
        LightmapFilter::Nearest => at(p.x.floor() as i32, p.y.floor() as i32),
        LightmapFilter::Bilinear => {
            let q = p - 0.5;
            let (x, y) = (q.x.floor(), q.y.floor());
            let (fx, fy) = (q.x - x, q.y - y);
            let (x, y) = (x as i32, y as i32);
            let top = at(x, y).lerp(at(x + 1, y), fx);
            let bottom = at(x, y + 1).lerp(at(x + 1, y + 1), fx);
            top.lerp(bottom, fy)
        }
    }
}

/// The chart of texel (x, y): its raster chart, or its triangle's cell in the grid.
pub fn chart_of(page: &Page, x: u32, y: u32) -> Option<u32> {
    let t = page.owner(x, y)?;
    Some(match &page.ownership {
        Ownership::Raster { chart, .. } => chart[t as usize],
        Ownership::Grid { .. } => t,
    })
}

/// How an invalid texel takes its valid neighbours' values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fill {
    /// Their mean (direction sums).
    Mean,
    /// The darkest of them (light): a texel under a wall that stands on its chart lies between
    /// two rooms, and the renderer's bilinear read beside the wall must not carry the lit one
    /// into the dark one; the junction reads as a contact shadow instead.
    Darkest,
}

/// Replaces invalid texels (inside geometry) by their valid 8-neighbours of the same chart as
/// `rule` says, growing inwards for up to `rounds` rings; returns how many were filled.
pub fn fill_invalid(page: &Page, lm: &mut Lightmap, valid: &mut [bool], rounds: u32, rule: Fill) -> usize {
    let (w, h) = (page.width as i32, page.height as i32);
    let mut filled = 0;
    for _ in 0..rounds {
        let mut updates = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if valid[i] {
                    continue;
                }
                let Some(chart) = chart_of(page, x as u32, y as u32) else { continue };
                let (mut sum, mut n, mut darkest) = (Vec3::ZERO, 0, None::<Vec3>);
                for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    if valid[j] && chart_of(page, nx as u32, ny as u32) == Some(chart) {
                        let v = Vec3::from(lm.texels[j]);
                        sum += v;
                        n += 1;
                        if darkest.is_none_or(|d| luminance(v) < luminance(d)) {
                            darkest = Some(v);
                        }
                    }
                }
                match (rule, darkest) {
                    (Fill::Darkest, Some(d)) => updates.push((i, d)),
                    (Fill::Mean, Some(_)) => updates.push((i, sum / n as f32)),
                    _ => {}
                }
            }
        }
        if updates.is_empty() {
            break;
        }
        for (i, v) in updates {
            lm.texels[i] = v.to_array();
            valid[i] = true;
            filled += 1;
        }
    }
    filled
}
