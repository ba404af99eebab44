// The probe view: each irradiance probe a small sphere lit by its own SH (albedo 1, so a
// sphere shows E/π), an invalid one red. Camera-facing quads with the sphere's normal worked
// out per fragment; passes/light_probes/sample.wgsl is prepended.

// The head of struct View in passes/lightmap/shader.wgsl.
struct View {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // xy: the quad's corner in [−1, 1]²; z: the probe.
    @location(0) corner: vec3<f32>,
    @location(1) right: vec3<f32>,
    @location(2) up: vec3<f32>,
    @location(3) toward: vec3<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) v: u32, @builtin(instance_index) i: u32) -> VsOut {
    let corners = array<vec2<f32>, 4>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
    let c = corners[v];
    let centre = probe_position(i);
    let toward = normalize(view.camera_pos.xyz - centre);
    let side = select(vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0), abs(toward.y) > 0.99);
    let right = normalize(cross(side, toward));
    let up = cross(toward, right);
    let r = probe_data[1].y;
    var out: VsOut;
    out.clip = view.view_proj * vec4<f32>(centre + (right * c.x + up * c.y) * r, 1.0);
    out.corner = vec3<f32>(c, f32(i));
    out.right = right;
    out.up = up;
    out.toward = toward;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.corner.xy, in.corner.xy);
    if d2 > 1.0 {
        discard;
    }
    let i = u32(in.corner.z + 0.5);
    if !probe_valid(i) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let n = normalize(in.right * in.corner.x + in.up * in.corner.y + in.toward * sqrt(1.0 - d2));
    return vec4<f32>(probe_sh(i, n) / 3.14159265358979, 1.0);
}
