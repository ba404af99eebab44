// The shadow pass: every batch's depth seen from a runtime light (mixed lighting), one layer
// of the shadow-map array at a time: a sun's orthographic clip depth, or a spot's or point
// light's distance / far, so the lightmap pass compares either with one bias.

// Mirrors LayerUniform in map.rs.
struct Light {
    view_proj: mat4x4<f32>,
    // xyz: the light's position; w: far of a distance map, 0 for clip depth.
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> layer: Light;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>) -> VsOut {
    var out: VsOut;
    out.clip = layer.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @builtin(frag_depth) f32 {
    if layer.light.w > 0.0 {
        return clamp(distance(in.world, layer.light.xyz) / layer.light.w, 0.0, 1.0);
    }
    return in.clip.z;
}
