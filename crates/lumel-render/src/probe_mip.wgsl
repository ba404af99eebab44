// One mip of a probe cube: each texel the mean of its 2×2 children in the level above, read
// through cube lookups at the children's centres (seamless across face edges).

@group(0) @binding(0) var src: texture_cube<f32>;
@group(0) @binding(1) var src_sampler: sampler;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) face: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) face: u32) -> VsOut {
    var out: VsOut;
    let p = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    out.clip = vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
    out.face = face;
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
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let n = max(f32(textureDimensions(src).x) * 0.5, 1.0);
    var sum = vec4<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        let o = vec2<f32>(f32(k & 1u), f32(k >> 1u)) * 0.5 - 0.25;
        sum += textureSampleLevel(src, src_sampler, face_dir(in.face, (in.clip.xy + o) / n), 0.0);
    }
    return sum * 0.25;
}

// The texel itself (read-back through a 2D target: copies out of cube images read zeros on
// lavapipe).
@fragment
fn fs_copy(in: VsOut) -> @location(0) vec4<f32> {
    let n = f32(textureDimensions(src).x);
    return textureSampleLevel(src, src_sampler, face_dir(in.face, in.clip.xy / n), 0.0);
}
