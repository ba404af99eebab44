// Lightmap pass: the paper's texture stages.
//   albedo   = surface layers(base(uv·T) × base_factor)
//   radiance = lit layers(albedo × E(uv1) × intensity / π) + emissive,
// E optionally darkened by the baked AO channel (the lightmap's alpha). The layer stages are
// written in per material (material_shader.rs); without layers this is base × lightmap.
// Writes scene-referred radiance into the HDR target; exposure and tone map come later.

const PI: f32 = 3.14159265358979;

struct View {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // x: 1 = lightmaps on, 0 = E = π everywhere; y: AO multiplier strength.
    flags: vec4<f32>,
};

// Mirrors LayerUniform in material_shader.rs.
struct Layer {
    factor: vec4<f32>,
    uv_x: vec4<f32>,
    uv_y: vec4<f32>,
    uv_t: vec4<f32>,
    mask_uv_x: vec4<f32>,
    mask_uv_y: vec4<f32>,
    mask_uv_t: vec4<f32>,
    band_axis: vec4<f32>,
    // min, max, falloff of the height band; strength.
    band: vec4<f32>,
};

// Mirrors MaterialUniform in gpu_scene.rs.
struct Material {
    base_factor: vec4<f32>,
    uv_x: vec4<f32>,
    uv_y: vec4<f32>,
    uv_t: vec4<f32>,
    emissive: vec4<f32>,
    alpha_cutoff: f32,
    lightmap_intensity: f32,
    base_uv_set: u32,
    blend: u32,
    layers: array<Layer, 8>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;
@group(1) @binding(3) var lightmap_tex: texture_2d<f32>;
@group(1) @binding(4) var lightmap_sampler: sampler;
//@LAYER_BINDINGS

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) uv1: vec2<f32>,
    @location(4) color: vec4<f32>,
    @location(5) tangent: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv0: vec2<f32>,
    @location(1) uv1: vec2<f32>,
    @location(2) normal: vec3<f32>,
    @location(3) world: vec3<f32>,
    @location(4) color: vec4<f32>,
    @location(5) tangent: vec4<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = view.view_proj * vec4<f32>(v.position, 1.0);
    out.uv0 = v.uv0;
    out.uv1 = v.uv1;
    out.normal = v.normal;
    out.world = v.position;
    out.color = v.color;
    out.tangent = v.tangent;
    return out;
}

fn transform_uv(x: vec4<f32>, y: vec4<f32>, t: vec4<f32>, uv: vec2<f32>) -> vec2<f32> {
    return x.xy * uv.x + y.xy * uv.y + t.xy;
}

// The trapezoid of a height-band mask (lumel_scene::height_band).
fn height_band(h: f32, lo: f32, hi: f32, falloff: f32) -> f32 {
    if falloff > 0.0 {
        return clamp(min((h - (lo - falloff)) / falloff, (hi + falloff - h) / falloff), 0.0, 1.0);
    }
    return select(0.0, 1.0, lo <= h && h <= hi);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let uv_in = select(in.uv0, in.uv1, material.base_uv_set == 1u);
    let base = textureSample(base_tex, base_sampler, transform_uv(material.uv_x, material.uv_y, material.uv_t, uv_in))
        * material.base_factor;
    let lm = textureSample(lightmap_tex, lightmap_sampler, in.uv1);
    var c = base.rgb;
    //@SURFACE_LAYERS
    let ao = 1.0 - view.flags.y * (1.0 - lm.a);
    let e = select(vec3<f32>(PI), lm.rgb * material.lightmap_intensity * ao, view.flags.x > 0.5);
    c = c * e / PI;
    //@LIT_LAYERS
    // Every sample is taken above, in uniform control flow.
    if material.alpha_cutoff >= 0.0 && base.a < material.alpha_cutoff {
        discard;
    }
    let alpha = select(1.0, base.a, material.blend == 1u);
    return vec4<f32>(c + material.emissive.rgb, alpha);
}
