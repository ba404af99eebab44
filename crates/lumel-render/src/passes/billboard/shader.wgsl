// Billboards: instanced quads turned towards the eye (spherical) or about an axis
// (cylindrical), showing a flipbook frame of a sprite sheet (lumel_scene::billboards has the
// CPU references of the basis and the frame formula). Depth-tested by hand against the scene's
// depth (no depth writes), with optional soft edges; lit by the baked light where each stands.

const PI: f32 = 3.14159265358979;

// The head of `View` in passes/lightmap/shader.wgsl (flags.x: lightmaps on; flags.w: time).
struct View {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    flags: vec4<f32>,
};

// Mirrors SetUniform in sets.rs.
struct Set {
    tint: vec4<f32>,
    // xyz: cylinder axis; w: 0 spherical, 1 cylindrical.
    axis: vec4<f32>,
    // cols, rows, frames, play mode (0 loop, 1 once, 2 ping-pong).
    grid: vec4<u32>,
    // fps, frame blending (0/1), alpha cutoff (< 0: none), soft distance.
    timing: vec4<f32>,
    // lit (0/1), unlit intensity, blend mode (0 test, 1 alpha, 2 additive, 3 premultiplied), -.
    shading: vec4<f32>,
};

// znear, zfar of the camera.
struct Frame {
    clip: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(1) @binding(0) var<uniform> bset: Set;
@group(1) @binding(1) var sheet: texture_2d<f32>;
@group(1) @binding(2) var sheet_sampler: sampler;
// Bound as unfilterable float, not texture_depth_2d: GL cannot textureLoad a depth texture.
@group(2) @binding(0) var scene_depth: texture_2d<f32>;
@group(2) @binding(1) var<uniform> frame: Frame;

struct Instance {
    @location(0) position_rotation: vec4<f32>,
    // width, height, start time, -.
    @location(1) size_start: vec4<f32>,
    // rgb: baked irradiance (lux); w: 1 when baked.
    @location(2) light: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv_a: vec2<f32>,
    @location(1) uv_b: vec2<f32>,
    @location(2) @interpolate(flat) mix_light: vec4<f32>,
    @location(3) view_depth: f32,
};

fn frame_index(k: u32, n: u32, mode: u32) -> u32 {
    if mode == 0u {
        return k % n;
    }
    if mode == 1u {
        return min(k, n - 1u);
    }
    if n == 1u {
        return 0u;
    }
    let period = 2u * (n - 1u);
    let m = k % period;
    return select(period - m, m, m < n);
}

fn frame_uv(k: u32, corner: vec2<f32>) -> vec2<f32> {
    let cols = max(bset.grid.x, 1u);
    let cell = vec2<f32>(1.0 / f32(cols), 1.0 / f32(max(bset.grid.y, 1u)));
    let origin = vec2<f32>(f32(k % cols), f32(k / cols)) * cell;
    // Image rows run down; the quad's corner.y runs up.
    return origin + vec2<f32>(corner.x, 1.0 - corner.y) * cell;
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: Instance) -> VsOut {
    let corner = vec2<f32>(f32(vi & 1u), f32(vi >> 1u));
    let p = inst.position_rotation.xyz;
    let to_eye = view.camera_pos.xyz - p;
    var right: vec3<f32>;
    var up: vec3<f32>;
    var offset: vec2<f32>;
    if bset.axis.w > 0.5 {
        // Cylindrical: up stays on the axis, the position is the foot.
        let a = bset.axis.xyz;
        let flat_to_eye = to_eye - a * dot(to_eye, a);
        var n = vec3<f32>(0.0, 0.0, 1.0);
        if dot(flat_to_eye, flat_to_eye) > 1e-12 {
            n = normalize(flat_to_eye);
        }
        right = cross(a, n);
        up = a;
        offset = vec2<f32>(corner.x - 0.5, corner.y);
    } else {
        // Spherical: the normal points at the eye, the position is the centre.
        var n = vec3<f32>(0.0, 0.0, 1.0);
        if dot(to_eye, to_eye) > 1e-12 {
            n = normalize(to_eye);
        }
        let helper = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.y) > 0.999);
        let r0 = normalize(cross(helper, n));
        let u0 = cross(n, r0);
        let s = sin(inst.position_rotation.w);
        let c = cos(inst.position_rotation.w);
        right = r0 * c + u0 * s;
        up = u0 * c - r0 * s;
        offset = corner - 0.5;
    }
    let world = p + right * (offset.x * inst.size_start.x) + up * (offset.y * inst.size_start.y);
    var out: VsOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.view_depth = out.clip.w;
    let n = max(bset.grid.z, 1u);
    let x = max((view.flags.w - inst.size_start.z) * bset.timing.x, 0.0);
    let k = u32(floor(x));
    out.uv_a = frame_uv(frame_index(k, n, bset.grid.w), corner);
    out.uv_b = frame_uv(frame_index(k + 1u, n, bset.grid.w), corner);
    var light = vec3<f32>(PI);
    if inst.light.w > 0.5 && view.flags.x > 0.5 {
        light = inst.light.rgb;
    }
    var scale = light / PI;
    if bset.shading.x < 0.5 {
        scale = vec3<f32>(bset.shading.y);
    }
    out.mix_light = vec4<f32>(scale, select(0.0, fract(x), bset.timing.y > 0.5));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let texel = textureSample(sheet, sheet_sampler, in.uv_a);
    let next = textureSample(sheet, sheet_sampler, in.uv_b);
    let c = mix(texel, next, in.mix_light.w) * bset.tint;
    // The depth test, by hand: the scene's depth is bound for reading.
    let d = textureLoad(scene_depth, vec2<i32>(in.clip.xy), 0).x;
    if in.clip.z >= d {
        discard;
    }
    var fade = 1.0;
    if bset.timing.w > 0.0 {
        let znear = frame.clip.x;
        let zfar = frame.clip.y;
        let scene_z = znear * zfar / (zfar - d * (zfar - znear));
        fade = clamp((scene_z - in.view_depth) / bset.timing.w, 0.0, 1.0);
    }
    let rgb = c.rgb * in.mix_light.rgb;
    let mode = u32(bset.shading.z + 0.5);
    if mode == 0u {
        if c.a < bset.timing.z {
            discard;
        }
        return vec4<f32>(rgb, 1.0);
    }
    if mode == 2u {
        return vec4<f32>(rgb * fade, 0.0);
    }
    if mode == 3u {
        return vec4<f32>(rgb * fade, c.a * fade);
    }
    return vec4<f32>(rgb, c.a * fade);
}
