//! What light transport needs to know of a surface: its diffuse albedo and its emission,
//! from the material's factors and textures (linear RGB).

use glam::{Vec2, Vec3};
use lumel_scene::{Material, Mesh, Scene, Texture, TextureRef};

/// Per texture, its bytes decoded to linear floats once.
pub struct Shading<'a> {
    scene: &'a Scene,
    linear: Vec<Vec<[f32; 4]>>,
}

impl<'a> Shading<'a> {
    pub fn new(scene: &'a Scene) -> Self {
        Self { scene, linear: scene.textures.iter().map(decode).collect() }
    }

    fn material(&self, mesh: &Mesh) -> &Material {
        &self.scene.materials[mesh.material]
    }

    /// Diffuse reflectance ρ at barycentrics `bary` of a triangle, each channel in [0, 1].
    pub fn albedo(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Vec3 {
        let m = &self.scene.meshes[mesh];
        let mat = self.material(m);
        let mut rho = mat.base_color.truncate();
        if let Some(t) = &mat.base_color_texture {
            rho *= self.lookup(t, m, triangle, bary).truncate();
        }
        rho.clamp(Vec3::ZERO, Vec3::ONE)
    }

    /// Emitted radiance (cd/m², linear RGB) at barycentrics `bary` of a triangle.
    pub fn emission(&self, mesh: usize, triangle: usize, bary: [f32; 3]) -> Vec3 {
        let m = &self.scene.meshes[mesh];
        let mat = self.material(m);
        if mat.emissive == Vec3::ZERO {
            return Vec3::ZERO;
        }
        match &mat.emissive_texture {
            Some(t) => mat.emissive * self.lookup(t, m, triangle, bary).truncate(),
            None => mat.emissive,
        }
    }

    /// Whether any material emits light.
    pub fn has_emission(&self) -> bool {
        self.scene.materials.iter().any(|m| m.emissive != Vec3::ZERO)
    }

    /// Nearest texel of texture `t` at the triangle point, linear RGBA.
    fn lookup(&self, t: &TextureRef, m: &Mesh, triangle: usize, bary: [f32; 3]) -> glam::Vec4 {
        let tex = &self.scene.textures[t.texture];
        let uvs = if t.tex_coord == 1 { m.uv1.as_deref().unwrap_or(&m.uv0) } else { &m.uv0 };
        let uv: Vec2 = (0..3).map(|c| uvs[m.indices[3 * triangle + c] as usize] * bary[c]).sum();
        let uv = t.transform.apply(uv);
        let wrap = |x: f32, n: u32| ((x - x.floor()) * n as f32).min(n as f32 - 1.0) as u32;
        let (x, y) = (wrap(uv.x, tex.width), wrap(uv.y, tex.height));
        glam::Vec4::from(self.linear[t.texture][(y * tex.width + x) as usize])
    }
}

/// Texture bytes to linear floats (sRGB colour channels decoded; alpha is always linear).
fn decode(t: &Texture) -> Vec<[f32; 4]> {
    let srgb = |v: f32| if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) };
    t.rgba8
        .chunks_exact(4)
        .map(|p| {
            let f = p.iter().map(|&b| b as f32 / 255.0).collect::<Vec<_>>();
            let c = |i: usize| if t.srgb { srgb(f[i]) } else { f[i] };
            [c(0), c(1), c(2), f[3]]
        })
        .collect()
}
