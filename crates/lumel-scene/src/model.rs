//! The scene model every stage reads: world-space triangle meshes, materials, textures,
//! punctual lights, cameras and, once baked, lightmap pages.
//!
//! Units follow glTF 2.0: metres; point and spot intensity in candela (lm/sr), directional
//! intensity in lux (lm/m²). Colours are linear RGB.
//!
//! A lightmap texel stores **irradiance E in lux** (linear, per RGB channel, light colour
//! applied), the quantity three.js and MOZ_lightmap treat a light map as. A Lambertian
//! surface of albedo ρ shown under it has outgoing radiance L = ρ·E/π.

use crate::layers::MaterialLayer;
use crate::texture_ref::TextureRef;
use crate::ValidationError;
use glam::{Mat4, Vec2, Vec3, Vec4};
use std::path::PathBuf;

/// A whole scene, node transforms already applied (every mesh is in world space).
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The scene's name: the file stem, or the built-in name.
    pub name: String,
    /// File the scene was read from; `None` for built-in scenes.
    pub source: Option<PathBuf>,
    /// Triangle meshes, in world space.
    pub meshes: Vec<Mesh>,
    /// Materials, referenced by [`Mesh::material`].
    pub materials: Vec<Material>,
    /// Textures, referenced by [`TextureRef::texture`].
    pub textures: Vec<Texture>,
    /// Punctual and area lights.
    pub lights: Vec<Light>,
    /// Cameras the file brings, in file order.
    pub cameras: Vec<Camera>,
    /// Baked lightmap pages (the paper's G.L), referenced by [`Material::lightmap`].
    pub lightmaps: Vec<Lightmap>,
    /// Light from the sky; `None` is black.
    pub sky: Option<Sky>,
    /// Triangles dropped on import because their area was zero.
    pub degenerate_triangles: usize,
    /// Primitives skipped on import because they are points or lines.
    pub skipped_primitives: usize,
    /// Reflection probes (the paper's environment maps); empty: no reflections.
    pub probes: Vec<Probe>,
    /// Meshes that move at run time. A moving mesh is not baked: it casts no baked shadow and
    /// gets no lightmap page (its materials read their probe, or show their base colour).
    pub motions: Vec<Motion>,
    /// Billboard sets (smoke, fire, tree cards), drawn after the lightmapped meshes.
    pub billboards: Vec<crate::billboards::BillboardSet>,
    /// The file's node hierarchy, kept so the baked file gives the user's objects back
    /// ([`crate::graph`]); empty for a scene built in code.
    pub nodes: Vec<crate::graph::Node>,
    /// Boxes the bake fills with irradiance probes ([`crate::light_probes`]); empty: the
    /// bake's default volume over the scene.
    pub probe_volumes: Vec<crate::light_probes::ProbeVolume>,
    /// Irradiance probes placed by hand.
    pub probe_points: Vec<crate::light_probes::ProbePoint>,
    /// Names of still meshes lit by the irradiance probes instead of a lightmap page (small or
    /// detailed objects, Unity's "receive GI from light probes"): they cast baked shadows but
    /// get no page.
    pub probe_lit: Vec<String>,
    /// Baked irradiance probes, for what the lightmaps do not light (moving meshes, materials
    /// without a page).
    pub light_probes: Option<crate::light_probes::LightProbes>,
}

impl Scene {
    /// Whether the mesh named `name` is lit by the probes instead of a page.
    pub fn is_probe_lit(&self, name: &str) -> bool {
        self.probe_lit.iter().any(|n| n == name)
    }

    /// The motion of the mesh named `name`, if it moves.
    pub fn motion_of(&self, name: &str) -> Option<&Motion> {
        self.motions.iter().find(|m| m.mesh == name)
    }
}

/// A rigid turn of mesh `mesh` about the line through `pivot` along `axis`, one turn every
/// `period` seconds (negative: the other way), from its pose as stored at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Name of the mesh that moves ([`Mesh::name`]).
    pub mesh: String,
    /// A point on the axis, world space (metres).
    pub pivot: Vec3,
    /// Unit axis.
    pub axis: Vec3,
    /// Seconds a turn; negative turns the other way, 0 stands still.
    pub period: f32,
}

impl Motion {
    /// World transform at time `t` seconds.
    pub fn transform(&self, t: f32) -> Mat4 {
        let turns = if self.period != 0.0 { (t / self.period).fract() } else { 0.0 };
        let angle = turns * std::f32::consts::TAU;
        Mat4::from_translation(self.pivot)
            * Mat4::from_axis_angle(self.axis.normalize_or(Vec3::Y), angle)
            * Mat4::from_translation(-self.pivot)
    }

    /// `mesh` (its pose at t = 0) moved to time `t`: positions, normals and tangents.
    pub fn apply(&self, mesh: &Mesh, t: f32) -> Mesh {
        let m = self.transform(t);
        let mut out = mesh.clone();
        out.positions.iter_mut().for_each(|p| *p = m.transform_point3(*p));
        out.normals.iter_mut().for_each(|n| *n = m.transform_vector3(*n));
        if let Some(ts) = &mut out.tangents {
            ts.iter_mut().for_each(|t| *t = m.transform_vector3(t.truncate()).extend(t.w));
        }
        out
    }
}

/// A reflection probe: a cube map rendered around `position`, at load time (static) or
/// while the scene runs (dynamic).
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// The probe's name (its glTF node's).
    pub name: String,
    /// Centre of the cube map, world space (metres).
    pub position: Vec3,
    /// Side of each cube face in texels.
    pub size: u32,
    /// World AABB (min, max) for parallax-corrected (box-projected) lookups.
    pub box_extent: Option<(Vec3, Vec3)>,
    /// Re-rendered while running; else rendered once at upload.
    pub dynamic: bool,
    /// Faces a dynamic probe re-renders per frame (1..=6; 0 means 6).
    pub faces_per_frame: u32,
    /// A dynamic probe re-renders (all six faces) only in the frame after the scene changed.
    pub on_change: bool,
    /// Name of the mesh whose object is not drawn into this probe (the reflector itself).
    pub exclude: Option<String>,
}

impl Default for Probe {
    fn default() -> Self {
        Self {
            name: String::new(),
            position: Vec3::ZERO,
            size: 128,
            box_extent: None,
            dynamic: false,
            faces_per_frame: 6,
            on_change: false,
            exclude: None,
        }
    }
}

/// Indexed triangles in world space. All attribute arrays have `positions.len()` entries.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// The mesh's name (its glTF mesh's, or the OBJ object's).
    pub name: String,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// World-space vertex positions (metres).
    pub positions: Vec<Vec3>,
    /// Unit shading normals.
    pub normals: Vec<Vec3>,
    /// Base texture coordinates (TEXCOORD_0); zeros when the file has none.
    pub uv0: Vec<Vec2>,
    /// Lightmap coordinates (TEXCOORD_1), in [0,1] over the lightmap page.
    pub uv1: Option<Vec<Vec2>>,
    /// Vertex colours (glTF COLOR_0), linear RGBA; read by [`crate::MaskSource::VertexColor`] masks.
    pub colors: Option<Vec<Vec4>>,
    /// Tangents for normal mapping (glTF TANGENT): xyz unit, w = ±1 with
    /// bitangent = cross(normal, xyz) · w. Read from the file or generated (MikkTSpace).
    pub tangents: Option<Vec<Vec4>>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
    /// Lightmap texel size (world units per texel) for this mesh, overriding the scene's;
    /// from glTF `extras.lumel_texel_size` on its node, mesh or material.
    pub texel_size: Option<f32>,
    /// Where in [`Scene::nodes`] this mesh came from; `None` for a mesh built in code or a batch.
    pub origin: Option<crate::graph::Origin>,
    /// For a batch of the atlas: which input mesh and triangle each triangle is.
    pub provenance: Option<Box<crate::graph::Provenance>>,
}

/// How a material's alpha is used (glTF `alphaMode`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored.
    Opaque,
    /// Alpha-tested with this cutoff.
    Mask(f32),
    /// Alpha-blended over what is behind.
    Blend,
}

/// Binding of a material to a lightmap page.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightmapRef {
    /// Index into [`Scene::lightmaps`].
    pub page: usize,
    /// Multiplier applied to the stored values (MOZ_lightmap `intensity`).
    pub intensity: f32,
}

/// A surface's look: glTF metallic-roughness reduced to what lumel bakes and draws, plus
/// lumel's layers, lightmap and reflections.
#[derive(Clone, Debug)]
pub struct Material {
    /// The material's name.
    pub name: String,
    /// Linear RGBA factor.
    pub base_color: Vec4,
    /// Base colour texture (sRGB), multiplied with `base_color`.
    pub base_color_texture: Option<TextureRef>,
    /// How alpha is used.
    pub alpha_mode: AlphaMode,
    /// Both faces are lit and drawn; else back faces are culled.
    pub double_sided: bool,
    /// Kept for the normal-mapping stage.
    pub normal_texture: Option<TextureRef>,
    /// Linear emissive colour, strength applied (KHR_materials_emissive_strength).
    pub emissive: Vec3,
    /// Emissive texture (sRGB), multiplied with `emissive`.
    pub emissive_texture: Option<TextureRef>,
    /// The material's baked lightmap page; `None` before the bake.
    pub lightmap: Option<LightmapRef>,
    /// Bake a directional lightmap for this material's page (glTF `extras.lumel_directional_lightmap`,
    /// manifest `directional_lightmap`), so its normal map responds to baked light; `lumel bake
    /// --directional` does it for every page.
    pub directional_lightmap: bool,
    /// Texture stages applied to the albedo or the lit colour, in order (see [`crate::layers`]).
    pub layers: Vec<MaterialLayer>,
    /// Mirror reflection of the nearest probe at normal incidence (Schlick F0); 0: none.
    pub reflectivity: f32,
    /// 0 sharp .. 1 the blurriest probe mip (glTF roughnessFactor).
    pub roughness: f32,
    /// An animated normal map (water): the normal texture read twice, offset by
    /// `normal_scroll[k] · t` (UV units a second), the two normals combined by whiteout
    /// blending. `None`: a still normal map.
    pub normal_scroll: Option<[Vec2; 2]>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: String::new(),
            base_color: Vec4::ONE,
            base_color_texture: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
            normal_texture: None,
            emissive: Vec3::ZERO,
            emissive_texture: None,
            lightmap: None,
            directional_lightmap: false,
            layers: Vec::new(),
            reflectivity: 0.0,
            roughness: 1.0,
            normal_scroll: None,
        }
    }
}

/// An 8-bit RGBA image. `srgb` says whether the bytes are sRGB-encoded (base colour) or linear.
#[derive(Clone, Debug)]
pub struct Texture {
    /// The texture's name (its image's name or URI).
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// The bytes are sRGB-encoded; else linear.
    pub srgb: bool,
    /// `width * height * 4` bytes, rows top to bottom.
    pub rgba8: Vec<u8>,
}

/// What shape a light has and how its intensity reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Intensity in candela.
    Point,
    /// Intensity in candela; cone angles in radians from the axis (glTF falloff).
    Spot {
        /// Angle where the falloff starts; full intensity inside it.
        inner_cone: f32,
        /// Angle where the intensity reaches 0.
        outer_cone: f32,
    },
    /// Intensity in lux.
    Directional,
    /// A one-sided rectangle centred on `position`, emitting towards `direction`, `width` along
    /// `right` (unit, perpendicular to `direction`); intensity is its luminance in cd/m².
    Rect {
        /// Side along `right`, metres.
        width: f32,
        /// Side along `direction` × `right`, metres.
        height: f32,
        /// Unit direction of the `width` side.
        right: Vec3,
    },
    /// A one-sided disk centred on `position`, emitting towards `direction`; luminance in cd/m².
    Disk {
        /// Radius in metres.
        radius: f32,
    },
}

/// A light: punctual (glTF KHR_lights_punctual) or area (lumel's extras).
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// The light's name.
    pub name: String,
    /// Shape, and the unit `intensity` is in.
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Candela (point, spot), lux (directional) or cd/m² (rect, disk); see [`LightKind`].
    pub intensity: f32,
    /// Distance cut-off in metres (glTF `range`); `None` is infinite.
    pub range: Option<f32>,
    /// World position (unused by directional lights).
    pub position: Vec3,
    /// Unit direction the light travels (the node's −Z), for spot and directional lights.
    pub direction: Vec3,
    /// Size for soft shadows; 0 is sharp. Point and spot: radius in metres of the emitting
    /// sphere (a sphere light, intensity still in candela); directional: angular radius in
    /// radians of the source disc (the sun's is 0.0047). Unused by area lights.
    pub radius: f32,
    /// Mixed lighting: `Some(c)` when the light's direct light is drawn at run time rather
    /// than baked (the lightmaps hold its bounced light only) and channel `c` (0..4) of each
    /// page's [`Lightmap::shadowmask`] holds its baked visibility. `None`: fully baked.
    pub runtime: Option<u8>,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            name: String::new(),
            kind: LightKind::Point,
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Z,
            radius: 0.0,
            runtime: None,
        }
    }
}

/// Light arriving from infinitely far away in every direction not blocked by the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Sky {
    /// The same radiance (cd/m², linear RGB) from every direction: E = π·L on open ground.
    Uniform(Vec3),
    /// An equirectangular radiance map (cd/m² after `intensity`), laid out as
    /// [`EnvironmentMap::direction`] says; row 0 looks straight up (+Y).
    Map(EnvironmentMap),
}

/// An equirectangular radiance map, laid out as [`EnvironmentMap::direction`] says.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    /// Width in texels (u: 0 towards −X, ½ towards +X).
    pub width: u32,
    /// Height in texels (v: row 0 straight up, +Y).
    pub height: u32,
    /// Linear RGB radiance, cd/m² before `intensity`, rows top to bottom.
    pub texels: Vec<[f32; 3]>,
    /// Multiplier applied to every texel.
    pub intensity: f32,
}

/// Largest environment map accepted (16k × 8k).
pub const MAX_ENVIRONMENT_TEXELS: u64 = 1 << 27;

impl EnvironmentMap {
    /// Fails unless the map is non-empty, not too large, and every radiance is finite and
    /// non-negative.
    pub fn check(&self) -> Result<(), ValidationError> {
        let n = self.width as u64 * self.height as u64;
        if n == 0 || n > MAX_ENVIRONMENT_TEXELS || self.texels.len() as u64 != n {
            return Err(ValidationError(format!(
                "environment map is {}x{} with {} texels (at most {MAX_ENVIRONMENT_TEXELS} texels)",
                self.width,
                self.height,
                self.texels.len()
            )));
        }
        if !self.intensity.is_finite() || self.intensity < 0.0 {
            return Err(ValidationError(format!(
                "environment intensity {} is not a finite non-negative number",
                self.intensity
            )));
        }
        if let Some(i) = self.texels.iter().position(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0)) {
            let (x, y) = (i as u32 % self.width, i as u32 / self.width);
            return Err(ValidationError(format!(
                "environment texel ({x}, {y}) is {:?}: not finite and non-negative",
                self.texels[i]
            )));
        }
        Ok(())
    }

    /// The unit direction at texel-space point (u, v) ∈ [0,1]²: v = 0 straight up (+Y); u = 0
    /// towards −X, turning through −Z (u = ¼), +X (the centre, u = ½) and +Z (u = ¾), as
    /// three.js reads equirectangular maps (φ = 2πu − π from +X towards +Z).
    pub fn direction(u: f32, v: f32) -> Vec3 {
        let phi = std::f32::consts::TAU * u - std::f32::consts::PI;
        let theta = std::f32::consts::PI * v;
        Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
    }

    /// The (u, v) of a unit direction, inverse of [`EnvironmentMap::direction`].
    pub fn uv(d: Vec3) -> (f32, f32) {
        let theta = d.y.clamp(-1.0, 1.0).acos();
        let phi = d.z.atan2(d.x);
        ((phi + std::f32::consts::PI) / std::f32::consts::TAU, theta / std::f32::consts::PI)
    }

    /// Radiance towards direction `d` (nearest texel).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        let (u, v) = Self::uv(d);
        let x = ((u * self.width as f32) as u32).min(self.width - 1);
        let y = ((v * self.height as f32) as u32).min(self.height - 1);
        Vec3::from(self.texels[(y * self.width + x) as usize]) * self.intensity
    }
}

/// A perspective camera.
#[derive(Clone, Debug)]
pub struct Camera {
    /// The camera's name.
    pub name: String,
    /// Eye position, world space (metres).
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// World up the view is kept level with.
    pub up: Vec3,
    /// Vertical field of view in radians.
    pub yfov: f32,
    /// Near plane distance, metres.
    pub znear: f32,
    /// Far plane distance, metres.
    pub zfar: f32,
}

impl Camera {
    /// A camera at `from` looking at `to`, +Y up, `yfov` radians; near 0.05 m, far 1000 m.
    pub fn look_at(name: &str, from: Vec3, to: Vec3, yfov: f32) -> Self {
        Self {
            name: name.to_string(),
            position: from,
            forward: (to - from).normalize(),
            up: Vec3::Y,
            yfov,
            znear: 0.05,
            zfar: 1000.0,
        }
    }

    /// Right-handed world-to-view matrix.
    pub fn view(&self) -> Mat4 {
        Mat4::look_to_rh(self.position, self.forward, self.up)
    }

    /// Right-handed projection with wgpu's 0..1 depth range.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.yfov, aspect, self.znear, self.zfar)
    }
}

/// How the renderer samples a lightmap page.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightmapFilter {
    /// The paper's fix for the G.L grid: no filtering, no mipmaps.
    Nearest,
    /// Chart atlases with gutters.
    Bilinear,
}

/// One lightmap page: linear HDR irradiance (lux), rows top to bottom.
#[derive(Clone, Debug)]
pub struct Lightmap {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Irradiance per texel, lux, linear RGB; `width * height` of them.
    pub texels: Vec<[f32; 3]>,
    /// How the renderer samples the page.
    pub filter: LightmapFilter,
    /// Ambient occlusion per texel (1 open, 0 fully occluded), when baked: same layout.
    pub ao: Option<Vec<f32>>,
    /// Directional lightmap, when baked: per texel xyz = unit world-space dominant direction
    /// towards the light, w = directionality k ∈ [0, 1] (see [`crate::directional_irradiance`]).
    pub direction: Option<Vec<[f32; 4]>>,
    /// The page as it was stored in a GPU-ready encoding, when it was read from one; `texels`
    /// then hold its decode, so CPU readers see the same values the renderer samples. `None`
    /// for baked pages. Whoever changes `texels` must drop it.
    pub encoded: Option<EncodedPage>,
    /// Mixed lighting's shadowmask, when baked: per texel the visibility (0 shadowed, 1 lit)
    /// of the runtime lights, channel [`Light::runtime`] each; same layout as `texels`.
    pub shadowmask: Option<Vec<[f32; 4]>>,
}

/// A lightmap page in a compact encoding the renderer can upload as it is.
#[derive(Clone, Debug, PartialEq)]
pub enum EncodedPage {
    /// BC6H unsigned-float blocks (16 bytes per 4×4 texels, rows of blocks top to bottom), from
    /// a KTX2 page ([`crate::bc6h`]).
    Bc6h(Vec<u8>),
    /// RGBM bytes, 4 a texel ([`crate::rgbm`]): E = rgb · a · `range`, rgb and a linear.
    Rgbm {
        /// `width * height * 4` bytes, rows top to bottom.
        rgba8: Vec<u8>,
        /// The page's largest value (lux), what rgb = a = 1 decodes to.
        range: f32,
    },
}

impl Lightmap {
    /// A black `width` × `height` page.
    pub fn new(width: u32, height: u32, filter: LightmapFilter) -> Self {
        let texels = vec![[0.0; 3]; (width * height) as usize];
        Self { width, height, texels, filter, ao: None, direction: None, encoded: None, shadowmask: None }
    }

    /// The irradiance (lux) of texel (`x`, `y`), row 0 at the top.
    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.texels[(y * self.width + x) as usize]
    }
}

impl Mesh {
    /// Vertex `v`'s colour, white when the mesh has none.
    pub fn color(&self, v: usize) -> Vec4 {
        self.colors.as_ref().and_then(|c| c.get(v)).copied().unwrap_or(Vec4::ONE)
    }

    /// Vertex `v`'s tangent, +X with w = 1 where the mesh has none.
    pub fn tangent(&self, v: usize) -> Vec4 {
        self.tangents.as_ref().and_then(|t| t.get(v)).copied().unwrap_or(Vec4::new(1.0, 0.0, 0.0, 1.0))
    }
}

impl Scene {
    /// Triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }

    /// Axis-aligned bounds of all mesh positions, `None` for an empty scene.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.meshes.iter().flat_map(|m| m.positions.iter().copied());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }

    /// A camera framing the scene, for files that bring none.
    pub fn default_camera(&self) -> Camera {
        let (lo, hi) = self.bounds().unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let c = 0.5 * (lo + hi);
        let r = 0.5 * (hi - lo).length().max(1e-3);
        let from = c + Vec3::new(0.0, 0.35, 1.0).normalize() * r * 2.2;
        let mut cam = Camera::look_at("default", from, c, 50f32.to_radians());
        cam.znear = (r * 0.01).max(1e-3);
        cam.zfar = r * 20.0;
        cam
    }
}

impl Material {
    /// [`crate::validate_layers`] on this material's layers.
    pub fn validate_layers(&self, textures: usize) -> Result<(), ValidationError> {
        crate::layers::validate_layers(&self.layers, textures)
    }
}
