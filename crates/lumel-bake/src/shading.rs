//! What light transport needs to know of a surface: its diffuse albedo, its coverage (alpha)
//! and its emission, from the material's factors and textures (linear RGB). The albedo goes
//! through the material's surface layer stages (`lumel_scene::evaluate_layers`, the renderer's
//! reference), so ice, stains and rust colour the bounce light too; an AO mask reads 1 there
//! (the AO channel is being baked).
//!
//! Textures are read bilinearly with wrap from a mip pyramid (`texture.rs`). Bounce rays can
//! average the base colour over their footprint: the level comes from the ray cone's width
//! and the triangle's texel density (ray cones, Akenine-Möller et al., Ray Tracing Gems ch. 20:
//! λ = log₂(width · √(texel area / world area))).

use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{evaluate_layers, LayerInputs, LayerStage, MaskSource, Material, Mesh, Scene, TextureRef};

use crate::texture::MipTexture;

/// Per texture, its mip pyramid (built once).
pub struct Shading<'a> {
    scene: &'a Scene,
    textures: Vec<MipTexture<'a>>,
}

impl<'a> Shading<'a> {
    /// The shading of `scene`'s materials, their textures' mip pyramids built.
    pub fn new(scene: &'a Scene) -> Self {
        Self { scene, textures: scene.textures.iter().map(MipTexture::new).collect() }
    }

    fn material(&self, mesh: &Mesh) -> &Material {
        &self.scene.materials[mesh.material]
    }

    /// Diffuse reflectance ρ at barycentrics `bary` of a triangle, each channel in [0, 1]
    /// (finest texture level).
    pub fn albedo(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Vec3 {
        self.albedo_footprint(mesh, triangle, bary, 0.0)
    }

    /// ρ averaged over a footprint `width` metres across on the surface (a ray cone's width at
    /// the hit, divided by |cos θ| for the slant if the caller wants it); 0 reads the finest
    /// level, a footprint covering the whole texture its mean.
    pub fn albedo_footprint(&self, mesh: usize, triangle: usize, bary: [f32; 3], width: f32) -> Vec3 {
        let m = &self.scene.meshes[mesh];
        let mat = self.material(m);
        let mut rho = mat.base_color.truncate();
        if let Some(t) = &mat.base_color_texture {
            rho *= self.lookup(t, m, triangle, bary, width).truncate();
        }
        if !mat.layers.is_empty() {
            rho = self.surface_layers(mat, m, triangle, bary, width, rho);
        }
        rho.clamp(Vec3::ZERO, Vec3::ONE)
    }

    fn surface_layers(
        &self,
        mat: &Material,
        m: &Mesh,
        triangle: usize,
        bary: [f32; 3],
        width: f32,
        rho: Vec3,
    ) -> Vec3 {
        let at = |v: &dyn Fn(usize) -> Vec4| -> Vec4 {
            (0..3).map(|c| v(m.indices[3 * triangle + c] as usize) * bary[c]).sum()
        };
        let sample = |i: usize| {
            mat.layers[i].texture.as_ref().map_or(Vec4::ONE, |t| self.lookup(t, m, triangle, bary, width))
        };
        let mask_sample = |i: usize| match &mat.layers[i].mask.source {
            MaskSource::Texture { texture, .. } => self.lookup(texture, m, triangle, bary, width),
            _ => Vec4::ONE,
        };
        let inputs = LayerInputs {
            sample: &sample,
            mask_sample: &mask_sample,
            vertex_color: at(&|v| m.color(v)),
            ao: 1.0,
            position: at(&|v| m.positions[v].extend(1.0)).truncate(),
        };
        evaluate_layers(rho, &mat.layers, LayerStage::Surface, &inputs)
    }

    /// Base colour with alpha (factor × texture, finest level), unclamped.
    pub fn base_color(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Vec4 {
        let m = &self.scene.meshes[mesh];
        let mat = self.material(m);
        match &mat.base_color_texture {
            Some(t) => mat.base_color * self.lookup(t, m, triangle, bary, 0.0),
            None => mat.base_color,
        }
    }

    /// Coverage α (alpha factor × texture alpha, finest level) at a triangle point, what
    /// alpha-mask and blend modes compare and weigh.
    pub fn alpha(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> f32 {
        self.base_color(mesh, triangle, bary).w
    }

    /// Emitted radiance (cd/m², linear RGB) at barycentrics `bary` of a triangle.
    pub fn emission(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Vec3 {
        let m = &self.scene.meshes[mesh];
        let mat = self.material(m);
        if mat.emissive == Vec3::ZERO {
            return Vec3::ZERO;
        }
        match &mat.emissive_texture {
            Some(t) => mat.emissive * self.lookup(t, m, triangle, bary, 0.0).truncate(),
            None => mat.emissive,
        }
    }

    /// Whether any material emits light.
    pub fn has_emission(&self) -> bool {
        self.scene.materials.iter().any(|m| m.emissive != Vec3::ZERO)
    }

    /// Level of detail of texture `t` on a triangle for a footprint `width` metres across:
    /// log₂ of the texels the footprint spans, 0 at one texel or less.
    pub fn texture_lod(&self, t: &TextureRef, mesh: usize, triangle: usize, width: f32) -> f32 {
        self.lod(t, &self.scene.meshes[mesh], triangle, width)
    }

    fn lod(&self, t: &TextureRef, m: &Mesh, triangle: usize, width: f32) -> f32 {
        let uv = tex_uvs(t, m, triangle);
        let (w, h) = self.textures[t.texture].size();
        let texel_area = 0.5 * (uv[1] - uv[0]).perp_dot(uv[2] - uv[0]).abs() * (w * h) as f32;
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[m.indices[3 * triangle + k] as usize]);
        let world_area = 0.5 * (b - a).cross(c - a).length();
        if !(width > 0.0 && texel_area > 0.0 && world_area > 0.0) {
            return 0.0;
        }
        (width * (texel_area / world_area).sqrt()).log2().max(0.0)
    }

    /// Texture `t` at the triangle point, linear RGBA, over a footprint `width` metres across.
    fn lookup(&self, t: &TextureRef, m: &Mesh, triangle: usize, bary: [f32; 3], width: f32) -> Vec4 {
        let tex = &self.textures[t.texture];
        let uvs = tex_uvs(t, m, triangle);
        let uv: Vec2 = (0..3).map(|c| uvs[c] * bary[c]).sum();
        if width > 0.0 {
            tex.trilinear(uv, self.lod(t, m, triangle, width))
        } else {
            tex.bilinear(0, uv)
        }
    }
}

/// The triangle's texture coordinates for `t` (its UV set, KHR_texture_transform applied).
fn tex_uvs(t: &TextureRef, m: &Mesh, triangle: usize) -> [Vec2; 3] {
    let uvs = if t.tex_coord == 1 { m.uv1.as_deref().unwrap_or(&m.uv0) } else { &m.uv0 };
    [0, 1, 2].map(|c| t.transform.apply(uvs[m.indices[3 * triangle + c] as usize]))
}
