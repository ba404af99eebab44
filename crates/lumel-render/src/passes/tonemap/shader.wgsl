// Tone map pass: HDR radiance × exposure → Khronos PBR Neutral → display colour.
// Mirrors color::pbr_neutral on the CPU; keep the two in step.

struct Params {
    // x: exposure, y: 1 = encode sRGB here (non-sRGB swapchain), 0 = the target encodes.
    params: vec4<f32>,
    // Linear display colour shown where nothing was drawn (HDR alpha 0).
    clear: vec4<f32>,
};

@group(0) @binding(0) var hdr: texture_2d<f32>;
@group(0) @binding(1) var<uniform> u: Params;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the screen.
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
}

fn pbr_neutral(color_in: vec3<f32>) -> vec3<f32> {
    let start = 0.8 - 0.04;
    let desat = 0.15;
    let x = min(color_in.r, min(color_in.g, color_in.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    var c = color_in - offset;
    let peak = max(c.r, max(c.g, c.b));
    if peak < start {
        return c;
    }
    let d = 1.0 - start;
    let new_peak = 1.0 - d * d / (peak + d - start);
    c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0);
    return mix(c, vec3<f32>(new_peak), g);
}

fn linear_to_srgb(v: vec3<f32>) -> vec3<f32> {
    let c = clamp(v, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * c, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let h = textureLoad(hdr, vec2<i32>(pos.xy), 0);
    // max() also turns NaN into 0 on most hardware.
    let l = max(h.rgb * u.params.x, vec3<f32>(0.0));
    let cover = clamp(h.a, 0.0, 1.0);
    var rgb = clamp(pbr_neutral(l), vec3<f32>(0.0), vec3<f32>(1.0)) + u.clear.rgb * (1.0 - cover);
    if u.params.y > 0.5 {
        rgb = linear_to_srgb(rgb);
    }
    return vec4<f32>(rgb, cover + u.clear.a * (1.0 - cover));
}
