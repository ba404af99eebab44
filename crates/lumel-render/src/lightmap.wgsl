// Lightmap pass: radiance = base(uv0·T) × base_factor × E(uv1) × intensity / π + emissive,
// E optionally darkened by the baked AO channel (the lightmap's alpha).
// Writes scene-referred radiance into the HDR target; exposure and tone map come later.

const PI: f32 = 3.14159265358979;

struct View {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // x: 1 = lightmaps on, 0 = E = π everywhere; y: AO multiplier strength.
    flags: vec4<f32>,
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
};

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;
@group(1) @binding(3) var lightmap_tex: texture_2d<f32>;
@group(1) @binding(4) var lightmap_sampler: sampler;

struct VsIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) uv1: vec2<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv0: vec2<f32>,
    @location(1) uv1: vec2<f32>,
    @location(2) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VsIn) -> VsOut {
    var out: VsOut;
    out.clip = view.view_proj * vec4<f32>(v.position, 1.0);
    out.uv0 = v.uv0;
    out.uv1 = v.uv1;
    out.normal = v.normal;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let uv_in = select(in.uv0, in.uv1, material.base_uv_set == 1u);
    let uv = material.uv_x.xy * uv_in.x + material.uv_y.xy * uv_in.y + material.uv_t.xy;
    let base = textureSample(base_tex, base_sampler, uv) * material.base_factor;
    // Sampled before the discard so both samples stay in uniform control flow.
    let lm = textureSample(lightmap_tex, lightmap_sampler, in.uv1);
    if material.alpha_cutoff >= 0.0 && base.a < material.alpha_cutoff {
        discard;
    }
    let ao = 1.0 - view.flags.y * (1.0 - lm.a);
    let e = select(vec3<f32>(PI), lm.rgb * material.lightmap_intensity * ao, view.flags.x > 0.5);
    let radiance = base.rgb * e / PI + material.emissive.rgb;
    let alpha = select(1.0, base.a, material.blend == 1u);
    return vec4<f32>(radiance, alpha);
}
