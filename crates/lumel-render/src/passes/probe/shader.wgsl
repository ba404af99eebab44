// A probe's filter chain, one full-screen triangle per (cube face, mip):
//   fs_box:  radiance mip k = mean of its 2×2 children in mip k − 1, read through cube lookups
//            (seamless across face edges);
//   fs_ggx:  specular mip k = the radiance cube convolved with a GGX lobe of roughness
//            k / (levels − 1), N = V = R (Karis 2013), by filtered importance sampling
//            (Křivánek & Colbert 2008): each sample reads the radiance mip whose texel matches
//            the sample's solid angle, plus half a level (the bias closest to the exact
//            integral in tests/probes.rs: 48 samples, 0.8–1.1 % mean error on every mip);
//   fs_copy: the texel itself (face read-back through a 2D target: copies out of cube images
//            read zeros on lavapipe).
// The instance index carries face | mip << 3.

@group(0) @binding(0) var src: texture_cube<f32>;
@group(0) @binding(1) var src_sampler: sampler;

const PI: f32 = 3.14159265358979;
// Samples per texel (16: 2 % mean error, 32: 1.3–1.9 %, 48: 0.8–1.1 %; tests/probes.rs).
const GGX_SAMPLES: u32 = 48u;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) face: u32,
    @location(1) @interpolate(flat) mip: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) instance: u32) -> VsOut {
    var out: VsOut;
    let p = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    out.clip = vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
    out.face = instance & 7u;
    out.mip = instance >> 3u;
    return out;
}

// Vulkan's cube face selection table, inverted: the direction of (s, t) on `face`.
fn face_dir(face: u32, st: vec2<f32>) -> vec3<f32> {
    let sc = st.x * 2.0 - 1.0;
    let tc = st.y * 2.0 - 1.0;
    switch face {
        case 0u: { return vec3<f32>(1.0, -tc, -sc); }
        case 1u: { return vec3<f32>(-1.0, -tc, sc); }
        case 2u: { return vec3<f32>(sc, 1.0, tc); }
        case 3u: { return vec3<f32>(sc, -1.0, -tc); }
        case 4u: { return vec3<f32>(sc, -tc, 1.0); }
        default: { return vec3<f32>(-sc, -tc, -1.0); }
    }
}

@fragment
fn fs_box(in: VsOut) -> @location(0) vec4<f32> {
    let n = max(f32(textureDimensions(src).x) * 0.5, 1.0);
    var sum = vec4<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let o = vec2<f32>(f32(k & 1u), f32(k >> 1u)) * 0.5 - 0.25;
        sum += textureSampleLevel(src, src_sampler, face_dir(in.face, (in.clip.xy + o) / n), 0.0);
    }
    return sum * 0.25;
}

fn radical_inverse(i: u32) -> f32 {
    return f32(reverseBits(i)) * 2.3283064365386963e-10;
}

@fragment
fn fs_ggx(in: VsOut) -> @location(0) vec4<f32> {
    let levels = textureNumLevels(src);
    let size = f32(textureDimensions(src, in.mip).x);
    let n = normalize(face_dir(in.face, in.clip.xy / size));
    if in.mip == 0u || levels < 2u {
        return vec4<f32>(textureSampleLevel(src, src_sampler, n, 0.0).rgb, 1.0);
    }
    let roughness = f32(in.mip) / f32(levels - 1u);
    let a = roughness * roughness;
    let a2 = a * a;
    // Tangent frame around n.
    let up = select(vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(1.0, 0.0, 0.0), abs(n.z) > 0.999);
    let tx = normalize(cross(up, n));
    let ty = cross(n, tx);
    let base = f32(textureDimensions(src, 0u).x);
    let texel_solid_angle = 4.0 * PI / (6.0 * base * base);
    var sum = vec3<f32>(0.0);
    var weight = 0.0;
    for (var i = 0u; i < GGX_SAMPLES; i++) {
        let u = vec2<f32>((f32(i) + 0.5) / f32(GGX_SAMPLES), radical_inverse(i));
        let phi = 2.0 * PI * u.y;
        let cos_t = sqrt((1.0 - u.x) / (1.0 + (a2 - 1.0) * u.x));
        let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
        let h = tx * (sin_t * cos(phi)) + ty * (sin_t * sin(phi)) + n * cos_t;
        let l = 2.0 * dot(n, h) * h - n;
        let nl = dot(n, l);
        if nl > 0.0 {
            // pdf(l) = D(h)·(n·h) / (4 (v·h)) = D(h) / 4 with v = n.
            let d = a2 / (PI * pow(cos_t * cos_t * (a2 - 1.0) + 1.0, 2.0));
            let sample_solid_angle = 4.0 / (f32(GGX_SAMPLES) * max(d, 1e-8));
            let lod = clamp(0.5 * log2(sample_solid_angle / texel_solid_angle) + 0.5, 0.0, f32(levels - 1u));
            sum += textureSampleLevel(src, src_sampler, l, lod).rgb * nl;
            weight += nl;
        }
    }
    return vec4<f32>(sum / max(weight, 1e-8), 1.0);
}

@fragment
fn fs_copy(in: VsOut) -> @location(0) vec4<f32> {
    let n = f32(textureDimensions(src).x);
    return textureSampleLevel(src, src_sampler, face_dir(in.face, in.clip.xy / n), 0.0);
}
