//! How a material reads a texture: which texture, which UV set, which UV transform.

use glam::Vec2;

/// 2D affine transform of texture coordinates (KHR_texture_transform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Translation, UV units.
    pub offset: Vec2,
    /// Rotation in radians, counter-clockwise in UV space.
    pub rotation: f32,
    /// Scale along u and v.
    pub scale: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE }
    }
}

impl UvTransform {
    /// Column-major 3×3 (as three columns) in the order glTF specifies: T · R · S.
    pub fn matrix(&self) -> [[f32; 3]; 3] {
        let (s, c) = self.rotation.sin_cos();
        [
            [c * self.scale.x, -s * self.scale.x, 0.0],
            [s * self.scale.y, c * self.scale.y, 0.0],
            [self.offset.x, self.offset.y, 1.0],
        ]
    }

    /// `uv` transformed by [`UvTransform::matrix`].
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let m = self.matrix();
        Vec2::new(m[0][0] * uv.x + m[1][0] * uv.y + m[2][0], m[0][1] * uv.x + m[1][1] * uv.y + m[2][1])
    }
}

/// A texture binding of a material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`Scene::textures`].
    pub texture: usize,
    /// Which UV set (0 or 1) it reads.
    pub tex_coord: u32,
    /// Applied to the UV set before sampling.
    pub transform: UvTransform,
}
