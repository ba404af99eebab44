//! Direct light, one sample of every light per call: punctual lights (sharp, or spheres and a
//! sun disc with a radius), rect and disk area lights, emissive triangles, an environment-map
//! sky by its own importance sampling combined by multiple importance sampling with a
//! cosine-distributed ray. Each estimate is irradiance in lux with the shadow ray's
//! transmittance.
//!
//! Emissive triangles, when at most [`ANALYTIC_EMITTERS`] and none textured, are lit in closed
//! form ([`polygon`]): only their shadows are sampled, one ray towards a point of a triangle
//! picked by its unshadowed share, and the texel's samples combine as a ratio estimator
//! ([`EmitterRatio`]): noise-free where nothing stands between, and one ray fewer a sample.
//! Otherwise one is chosen by power and weighted against the cosine ray (balance heuristic).

use super::polygon;
use super::sampling::{concentric_disk, cosine_hemisphere, uniform_cone, uniform_triangle, TexelSampler};
use super::sky::SkyDistribution;
use crate::bvh::Ray;
use crate::direct::incidence;
use crate::geometry::SceneGeometry;
use crate::surface::SurfacePoint;
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::color::luminance;
use lumel_scene::{Light, LightKind, Sky};

/// Sample dimensions: 0 is the point within the texel, 1 the bounce direction, then these.
const DIM_LIGHTS: u32 = 8;

/// Emitters up to this many triangles, all of one radiance each, are lit in closed form. The
/// closed form costs about 65 ns a triangle a sample (2 cores of an AMD EPYC), so past this
/// it costs more than the rays it saves.
const ANALYTIC_EMITTERS: usize = 16;

/// Emissive triangles of the scene, chosen in proportion to their emitted power.
struct Emitters {
    /// (mesh, triangle, area).
    tris: Vec<(usize, usize, f32)>,
    /// Corners and radiance of each triangle, when their unshadowed light is computed in
    /// closed form ([`polygon`]): few enough, none textured.
    analytic: Option<Vec<([Vec3; 3], Vec3)>>,
    /// Cumulative power, normalised to end at 1.
    cdf: Vec<f32>,
    /// Probability of each triangle.
    pmf: Vec<f32>,
    /// Index into `tris` of each emissive (mesh, triangle).
    index: std::collections::HashMap<(usize, usize), usize>,
}

pub struct DirectLight<'a> {
    geo: &'a SceneGeometry<'a>,
    lights: &'a [Light],
    emitters: Emitters,
    sky: Option<&'a Sky>,
    /// Importance sampling of an environment-map sky.
    sky_distribution: Option<SkyDistribution>,
}

impl<'a> DirectLight<'a> {
    /// `emissive`: whether emissive triangles are lights.
    pub fn new(geo: &'a SceneGeometry<'a>, emissive: bool) -> Self {
        let scene = geo.scene;
        let mut tris = Vec::new();
        let mut power = Vec::new();
        for (mi, m) in scene.meshes.iter().enumerate() {
            let e = scene.materials[m.material].emissive;
            if !emissive || e.max_element() <= 0.0 {
                continue;
            }
            for t in 0..m.indices.len() / 3 {
                let [a, b, c] = [0, 1, 2].map(|k| m.positions[m.indices[3 * t + k] as usize]);
                let area = 0.5 * (b - a).cross(c - a).length();
                if area > 0.0 {
                    tris.push((mi, t, area));
                    power.push(area * (e.x + e.y + e.z));
                }
            }
        }
        let total: f32 = power.iter().sum();
        let mut acc = 0.0;
        let cdf = power
            .iter()
            .map(|p| {
                acc += p / total;
                acc
            })
            .collect();
        let pmf = power.iter().map(|p| p / total).collect();
        let index = tris.iter().enumerate().map(|(i, &(m, t, _))| ((m, t), i)).collect();
        let analytic = analytic_emitters(scene, &tris);
        let emitters = Emitters { tris, analytic, cdf, pmf, index };
        let sky_distribution = match &scene.sky {
            Some(Sky::Map(map)) => SkyDistribution::new(map),
            _ => None,
        };
        Self { geo, lights: &scene.lights, emitters, sky: scene.sky.as_ref(), sky_distribution }
    }

    /// One sample (`i` of `n`) of every light at `sp`.
    pub fn sample(&self, sp: &SurfacePoint, s: &TexelSampler, i: u32, n: u32) -> DirectSample {
        let mut runtime = Vec3::ZERO;
        let mut mask = [(0.0, 0.0); 4];
        let mut e = Vec3::ZERO;
        let mut directions = Vec4::ZERO;
        let mut add = |e: &mut Vec3, c: Vec3, dir: Vec3| {
            *e += c;
            directions += weighted_direction(c, dir);
        };
        let mut rays = 0;
        for (k, light) in self.lights.iter().enumerate() {
            let u = s.get2(DIM_LIGHTS + k as u32, i, n);
            if let Some((dir, dist, irradiance)) = self.light(light, sp, u) {
                let arriving = irradiance * self.visible(sp, dir, dist);
                add(&mut e, arriving, dir);
                rays += 1;
                if let Some(c) = light.runtime.filter(|&c| c < 4) {
                    runtime += arriving;
                    let m = &mut mask[c as usize];
                    (m.0, m.1) = (m.0 + luminance(arriving), m.1 + luminance(irradiance));
                }
            }
        }
        let dim = DIM_LIGHTS + self.lights.len() as u32;
        let emissive = !self.emitters.tris.is_empty();
        let mut ratio = None;
        if let Some(tris) = &self.emitters.analytic {
            // Closed-form unshadowed light; one shadow ray towards a point picked by it.
            if let Some(r) = self.analytic_emitter(sp, tris, s.get1(dim, i, n), s.get2(dim + 1, i, n)) {
                add(&mut e, r.analytic * r.visible, r.direction);
                rays += 1;
                ratio = Some(r);
            }
        } else if emissive {
            // Emitters by light sampling, weighted against the cosine ray below (balance heuristic).
            let pick = s.get1(dim, i, n);
            let u = s.get2(dim + 1, i, n);
            if let Some((dir, dist, irradiance, pdf_light)) = self.emitter(sp, pick, u) {
                let pdf_cos = sp.normal.dot(dir) / std::f32::consts::PI;
                let w = pdf_light / (pdf_light + pdf_cos);
                add(&mut e, irradiance * w * self.visible(sp, dir, dist), dir);
                rays += 1;
            }
        }
        if let Some((dist, Sky::Map(map))) = self.sky_distribution.as_ref().zip(self.sky) {
            // The environment map by its own sampling, weighted against the cosine ray by the
            // power heuristic: a sun the cosine ray finds once in hundreds must not spike.
            let (dir, pdf_sky) = dist.sample(s.get2(dim + 3, i, n));
            let cos = sp.normal.dot(dir);
            if cos > 0.0 && sp.geometric_normal.dot(dir) > 0.0 && pdf_sky > 0.0 {
                let pdf_cos = cos / std::f32::consts::PI;
                let w = power_heuristic(pdf_sky, pdf_cos);
                let l = map.radiance(dir);
                add(&mut e, l * (cos * w / pdf_sky) * self.visible(sp, dir, f32::INFINITY), dir);
                rays += 1;
            }
        }
        let sampled_emitters = emissive && self.emitters.analytic.is_none();
        if sampled_emitters || self.sky.is_some() {
            // One cosine-distributed ray: emission it hits (weighted) and sky it escapes to.
            let dir = cosine_hemisphere(sp.normal, s.get2(dim + 2, i, n));
            if sp.geometric_normal.dot(dir) > 0.0 {
                rays += 1;
                let ray = Ray { origin: sp.ray_origin(dir, self.geo.eps), dir, tmax: self.geo.far };
                match self.geo.intersect(&ray) {
                    Some(hit) if sampled_emitters && !hit.back => {
                        if let Some(&k) = self.emitters.index.get(&(hit.mesh, hit.triangle)) {
                            let (_, _, area) = self.emitters.tris[k];
                            let cos_light = hit.point.geometric_normal.dot(-dir).abs().max(1e-8);
                            let pdf_light = self.emitters.pmf[k] / area * hit.t * hit.t / cos_light;
                            let pdf_cos = sp.normal.dot(dir) / std::f32::consts::PI;
                            let w = pdf_cos / (pdf_light + pdf_cos);
                            let le = self.geo.shading.emission(hit.mesh, hit.triangle, hit.bary);
                            add(&mut e, std::f32::consts::PI * le * w, dir);
                        }
                    }
                    None => {
                        let radiance = match self.sky {
                            Some(Sky::Uniform(l)) => *l,
                            Some(Sky::Map(map)) => match &self.sky_distribution {
                                Some(d) => {
                                    let pdf_cos = sp.normal.dot(dir) / std::f32::consts::PI;
                                    map.radiance(dir) * power_heuristic(pdf_cos, d.pdf(dir))
                                }
                                None => map.radiance(dir),
                            },
                            None => Vec3::ZERO,
                        };
                        add(&mut e, std::f32::consts::PI * radiance, dir);
                    }
                    _ => {}
                }
            }
        }
        DirectSample { irradiance: e, directions, rays, runtime, mask, ratio }
    }

    /// Transmittance from `sp` along unit `dir` for `dist` (short of the light by ε). The ray
    /// leaves from the offset origin aimed at the light's point itself: from an origin lifted
    /// by ε, a ray parallel to `dir` would meet a grazing emitter's plane short of `dist`.
    fn visible(&self, sp: &SurfacePoint, dir: Vec3, dist: f32) -> Vec3 {
        let origin = sp.ray_origin(dir, self.geo.eps);
        if !dist.is_finite() {
            return self.geo.transmittance(&Ray { origin, dir, tmax: dist });
        }
        let to = sp.position + dir * dist - origin;
        let len = to.length();
        let tmax = (len - 2.0 * self.geo.eps).max(0.0);
        self.geo.transmittance(&Ray { origin, dir: to / len.max(f32::MIN_POSITIVE), tmax })
    }

    /// Direction, distance and unshadowed irradiance of one sample of a light, if it faces `sp`.
    fn light(&self, light: &Light, sp: &SurfacePoint, u: Vec2) -> Option<(Vec3, f32, Vec3)> {
        light_sample(light, sp.position, u, facing(sp))
    }
}

/// Direction, distance and unshadowed irradiance at `p` of one sample `u` of a light, the
/// receiver's cosine given by `facing(direction)` (`None`: the receiver faces away).
pub fn light_sample(
    light: &Light,
    p: Vec3,
    u: Vec2,
    facing: impl Fn(Vec3) -> Option<f32>,
) -> Option<(Vec3, f32, Vec3)> {
    let colour = light.color * light.intensity;
    match light.kind {
        LightKind::Directional => {
            let axis = -light.direction.normalize();
            let l = if light.radius > 0.0 { uniform_cone(axis, light.radius.cos(), u) } else { axis };
            Some((l, f32::INFINITY, colour * facing(l)?))
        }
        LightKind::Point | LightKind::Spot { .. } => {
            let (to, d, scale) = incidence(light, p)?;
            if scale <= 0.0 {
                return None;
            }
            if light.radius <= 0.0 || d <= light.radius * 1.001 {
                return Some((to, d, colour * (scale * facing(to)?)));
            }
            // A sphere of radiance I / (π r²): uniform over the cone it subtends.
            let sin2 = (light.radius / d).powi(2);
            let cos_max = (1.0 - sin2).max(0.0).sqrt();
            let l = uniform_cone(to, cos_max, u);
            let solid = std::f32::consts::TAU * (1.0 - cos_max);
            let radiance = scale * d * d / (std::f32::consts::PI * light.radius * light.radius);
            Some((l, d - light.radius, colour * (radiance * solid * facing(l)?)))
        }
        LightKind::Rect { width, height, right } => {
            let up = light.direction.normalize().cross(right);
            let q = light.position + right * ((u.x - 0.5) * width) + up * ((u.y - 0.5) * height);
            area_point(p, q, light.direction.normalize(), width * height, colour, facing)
        }
        LightKind::Disk { radius } => {
            let n = light.direction.normalize();
            let (t, b) = super::sampling::basis(n);
            let d = concentric_disk(u) * radius;
            let q = light.position + t * d.x + b * d.y;
            area_point(p, q, n, std::f32::consts::PI * radius * radius, colour, facing)
        }
    }
}

/// The receiver's cosine towards unit `l` at `sp`, `None` when `l` leaves below its shading or
/// geometric horizon.
fn facing(sp: &SurfacePoint) -> impl Fn(Vec3) -> Option<f32> + '_ {
    |l| {
        let cos = sp.normal.dot(l);
        (cos > 0.0 && sp.geometric_normal.dot(l) > 0.0).then_some(cos)
    }
}

/// One area sample at `q` of a one-sided emitter facing `n`, of total `area`, radiance `l`.
fn area_point(
    p: Vec3,
    q: Vec3,
    n: Vec3,
    area: f32,
    radiance: Vec3,
    facing: impl Fn(Vec3) -> Option<f32>,
) -> Option<(Vec3, f32, Vec3)> {
    let to = q - p;
    let d2 = to.length_squared();
    if d2 <= 0.0 {
        return None;
    }
    let d = d2.sqrt();
    let l = to / d;
    let cos_light = n.dot(-l);
    if cos_light <= 0.0 {
        return None;
    }
    Some((l, d, radiance * (facing(l)? * cos_light * area / d2)))
}

impl DirectLight<'_> {
    /// The closed-form emitters at `sp`: their unshadowed irradiance, and a shadow ray towards
    /// a uniform point of one triangle picked in proportion to its share (`pick`, `u`).
    fn analytic_emitter(
        &self,
        sp: &SurfacePoint,
        tris: &[([Vec3; 3], Vec3)],
        pick: f32,
        u: Vec2,
    ) -> Option<EmitterRatio> {
        let mut share = [0.0f32; ANALYTIC_EMITTERS];
        let mut analytic = Vec3::ZERO;
        for (k, (corners, radiance)) in tris.iter().enumerate() {
            let e = polygon::triangle_irradiance(sp.position, sp.normal, *corners, *radiance);
            share[k] = luminance(e).max(0.0);
            analytic += e;
        }
        let total: f32 = share[..tris.len()].iter().sum();
        if total <= 0.0 || !total.is_finite() {
            return None;
        }
        let mut k = 0;
        let mut below = share[0];
        while k + 1 < tris.len() && below < pick * total {
            k += 1;
            below += share[k];
        }
        let (corners, radiance) = tris[k];
        let part = polygon::Clipped::above(sp.position, sp.normal, corners);
        let q = part.sample(u);
        let face = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
        let area = part.area() / (share[k] / total);
        let to = q - sp.position;
        let Some((direction, d, unshadowed)) =
            area_point(sp.position, q, face.normalize_or_zero(), area, radiance, facing(sp))
        else {
            // On the horizon, or below the geometric one: unshadowed, outside the ratio.
            return Some(EmitterRatio {
                analytic,
                visible: Vec3::ONE,
                weight: 0.0,
                direction: to.normalize_or_zero(),
            });
        };
        let visible = self.visible(sp, direction, d);
        Some(EmitterRatio { analytic, visible, weight: luminance(unshadowed), direction })
    }

    /// One sample of the emissive triangles: one chosen by power, a uniform point on it; with
    /// its density in solid angle.
    fn emitter(&self, sp: &SurfacePoint, pick: f32, u: Vec2) -> Option<(Vec3, f32, Vec3, f32)> {
        let em = &self.emitters;
        let k = em.cdf.partition_point(|&c| c < pick).min(em.tris.len() - 1);
        let (mesh, tri, area) = em.tris[k];
        let m = &self.geo.scene.meshes[mesh];
        let [a, b, c] = [0, 1, 2].map(|j| m.positions[m.indices[3 * tri + j] as usize]);
        let w = uniform_triangle(u);
        let q = a * w[0] + b * w[1] + c * w[2];
        let n = (b - a).cross(c - a).normalize_or_zero();
        let radiance = self.geo.shading.emission(mesh, tri, w);
        let (l, d, e) = area_point(sp.position, q, n, area / em.pmf[k], radiance, facing(sp))?;
        let pdf = em.pmf[k] / area * d * d / n.dot(-l);
        Some((l, d, e, pdf))
    }
}

/// One sample of every light at a point.
pub struct DirectSample {
    /// Irradiance (lux).
    pub irradiance: Vec3,
    /// xyz: Σ luminance · unit direction towards the light over the contributions, w: Σ
    /// luminance.
    pub directions: Vec4,
    /// Rays cast.
    pub rays: u32,
    /// The part of `irradiance` from runtime lights.
    pub runtime: Vec3,
    /// Per shadowmask channel: the luminance of its runtime light's sample as it arrives, and
    /// unshadowed.
    pub mask: [(f32, f32); 4],
    /// The closed-form emitters' part of `irradiance`, when they are lit so.
    pub ratio: Option<EmitterRatio>,
}

/// One sample of the emitters lit in closed form: `irradiance` holds `analytic · visible`.
/// Over a texel's samples, Σ weight · visible / Σ weight is the share of the unshadowed light
/// that arrives (Heitz et al. 2018's ratio estimator): exact where nothing casts a shadow.
#[derive(Clone, Copy, Debug)]
pub struct EmitterRatio {
    /// Unshadowed irradiance from every emitter (lux).
    pub analytic: Vec3,
    /// The shadow ray's transmittance.
    pub visible: Vec3,
    /// Luminance of the sample's unshadowed estimate (its f/p).
    pub weight: f32,
    /// Towards the sampled point.
    pub direction: Vec3,
}

/// A texel's sums of [`EmitterRatio`]s.
#[derive(Default)]
pub struct RatioSums {
    analytic: Vec3,
    shadowed: Vec3,
    weighted: Vec3,
    weight: f32,
}

impl RatioSums {
    /// Adds one sample.
    pub fn add(&mut self, r: &Option<EmitterRatio>) {
        if let Some(r) = r {
            self.analytic += r.analytic;
            self.shadowed += r.analytic * r.visible;
            self.weighted += r.visible * r.weight;
            self.weight += r.weight;
        }
    }

    /// What replaces the mean of `analytic · visible` over `n` samples in the texel's mean:
    /// the mean unshadowed light times the ratio estimate of its visible share.
    pub fn correction(&self, n: u32) -> Vec3 {
        if self.weight <= 0.0 || n == 0 {
            return Vec3::ZERO;
        }
        (self.analytic * (self.weighted / self.weight) - self.shadowed) / n as f32
    }
}

/// The emitters' corners and radiance if they are lit in closed form.
fn analytic_emitters(
    scene: &lumel_scene::Scene,
    tris: &[(usize, usize, f32)],
) -> Option<Vec<([Vec3; 3], Vec3)>> {
    if tris.is_empty() || tris.len() > ANALYTIC_EMITTERS {
        return None;
    }
    tris.iter()
        .map(|&(mi, t, _)| {
            let m = &scene.meshes[mi];
            let mat = &scene.materials[m.material];
            let corners = [0, 1, 2].map(|k| m.positions[m.indices[3 * t + k] as usize]);
            mat.emissive_texture.is_none().then_some((corners, mat.emissive))
        })
        .collect()
}

/// A texel's runtime light and shadowmask over its samples.
#[derive(Default)]
pub struct MixedSums {
    runtime: Vec3,
    mask: [(f32, f32); 4],
}

impl MixedSums {
    /// Adds one sample.
    pub fn add(&mut self, d: &DirectSample) {
        self.runtime += d.runtime;
        for (m, s) in self.mask.iter_mut().zip(d.mask) {
            (m.0, m.1) = (m.0 + s.0, m.1 + s.1);
        }
    }

    /// The mean runtime irradiance over `n` samples and each channel's visibility (1 where
    /// its light sends none: the runtime shading gives that 0 by itself).
    pub fn finish(&self, n: u32) -> (Vec3, Vec4) {
        let visibility =
            self.mask.map(|(lit, open)| if open > 0.0 { (lit / open).clamp(0.0, 1.0) } else { 1.0 });
        (self.runtime / n.max(1) as f32, Vec4::from_array(visibility))
    }
}

/// One contribution `c` arriving from unit `dir` for a directional lightmap: (lum · dir, lum).
pub fn weighted_direction(c: Vec3, dir: Vec3) -> Vec4 {
    let lum = luminance(c).max(0.0);
    (dir * lum).extend(lum)
}

/// Veach's power heuristic (β = 2): the weight of a sample drawn with density `a` against a
/// strategy of density `b`.
fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 {
        a2 / (a2 + b2)
    } else {
        0.0
    }
}
