//! The lightmap shader's interface on the Rust side (`shader.wgsl` and the stages
//! [`material_shader`](super::material_shader) writes into it): its vertex, the uniforms of bind
//! group 1 and their binding numbers, and how a page is read.

use lumel_scene::MAX_LAYERS;

/// Mirrors the vertex input of `shader.wgsl` (locations 0–5).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// World position, metres.
    pub position: [f32; 3],
    /// World normal (+Z when the mesh has none).
    pub normal: [f32; 3],
    /// Base texture UV.
    pub uv0: [f32; 2],
    /// Lightmap UV; zero when the mesh has none.
    pub uv1: [f32; 2],
    /// Linear RGBA vertex colour (white when the mesh has none).
    pub color: [f32; 4],
    /// xyz tangent, w bitangent sign (zero when the mesh has none).
    pub tangent: [f32; 4],
}

impl Vertex {
    /// The fields as shader locations 0–5.
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4, 5 => Float32x4
    ];

    /// The vertex buffer layout of the lightmap pipelines.
    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }
}

/// Mirrors `struct Material` in `shader.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniform {
    /// Linear RGBA factor.
    pub base_factor: [f32; 4],
    /// Columns of the 3×3 base UV transform (xyz used).
    pub uv_transform: [[f32; 4]; 3],
    /// rgb: emitted radiance added on top of the lit colour; w: the lightmap page (−1 none).
    pub emissive: [f32; 4],
    /// Alpha MASK cutoff; negative disables the test.
    pub alpha_cutoff: f32,
    /// Multiplier on E: the material's lightmap intensity × its page's own scale.
    pub lightmap_intensity: f32,
    /// Which UV set (0/1) the base texture reads.
    pub base_uv_set: u32,
    /// 1 for BLEND materials: output carries alpha.
    pub blend: u32,
    /// Columns of the normal texture's UV transform.
    pub normal_uv: [[f32; 4]; 3],
    /// xy, zw: UV velocities of an animated normal map's two reads.
    pub normal_scroll: [f32; 4],
    /// xy: UV1 scale onto the lightmap texture (`LightmapTexture::uv_scale`).
    pub lightmap_uv: [f32; 4],
    /// The layer stages' numbers, in stack order.
    pub layers: [LayerUniform; MAX_LAYERS],
}

/// Mirrors `struct Layer` in `shader.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LayerUniform {
    /// Linear RGBA factor on the layer texture (the layer's colour without one).
    pub factor: [f32; 4],
    /// Columns of the layer texture's UV transform.
    pub uv: [[f32; 4]; 3],
    /// Columns of the mask texture's UV transform.
    pub mask_uv: [[f32; 4]; 3],
    /// xyz: height-band axis.
    pub band_axis: [f32; 4],
    /// min, max, falloff of the height band; strength.
    pub band: [f32; 4],
}

/// First binding of the layer textures in bind group 1 (after uniform, base, sampler,
/// lightmap, lightmap sampler).
pub const FIRST_LAYER_BINDING: u32 = 5;

/// Most distinct layer textures one material may bind (16 per stage in wgpu's defaults, two
/// of them base and lightmap, one a probe cube).
pub const MAX_LAYER_TEXTURES: usize = 12;

/// Bindings of a reflective material's probe: uniform, cube texture, sampler.
pub const PROBE_BINDING: u32 = FIRST_LAYER_BINDING + MAX_LAYER_TEXTURES as u32;

/// Mirrors `struct Probe` of the reflection stage.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ProbeUniform {
    /// xyz: probe position; w: the cube's last mip level.
    pub position: [f32; 4],
    /// xyz: box min; w: 1 = box projection on.
    pub box_min: [f32; 4],
    /// xyz: box max.
    pub box_max: [f32; 4],
    /// x: reflectivity (Schlick F0); y: roughness.
    pub params: [f32; 4],
}

/// How the shader reads the lightmap page (`pages.rs`): `lm` is E in rgb (before
/// the material's multiplier) and AO in alpha whatever the texture.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LightmapFetch {
    /// Rgba16Float, AO in alpha.
    #[default]
    Float,
    /// BC6H (no alpha): UV1 scaled onto the padded texture; AO from its own texture if `ao`.
    Bc6h {
        /// The page has an AO channel (in a texture of its own).
        ao: bool,
    },
    /// RGBM, sampled as sRGB: E = rgb · a (the range is in the multiplier).
    Rgbm {
        /// The page has an AO channel (in a texture of its own).
        ao: bool,
    },
}
