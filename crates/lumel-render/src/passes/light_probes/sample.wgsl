// Irradiance from the baked probes (lumel_scene::light_probes; the buffers' layout is in
// passes/light_probes/data.rs). Mirrors LightProbes::sample: in the first grid holding the
// point (or the nearest, when no probe is hand-placed) the 8 probes round it, weighted
// trilinearly, by DDGI's smooth back-face term and by the Chebyshev test of their distance
// maps; outside every grid, the hand-placed probes by inverse square distance.

@group(0) @binding(3) var<storage, read> probe_data: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> probe_visibility: array<vec2<f32>>;

const PROBES_AT: u32 = 26u;
const PROBE_NORMAL_BIAS: f32 = 0.1;
// Hand-placed probes read per fragment, at most.
const MAX_POINT_PROBES: u32 = 64u;

fn probe_lighting_on() -> bool {
    return probe_data[1].x > 0.5 && probe_data[0].z > 0.5;
}

// Probe i's irradiance for unit normal n (lux), clamped at 0.
fn probe_sh(i: u32, n: vec3<f32>) -> vec3<f32> {
    let b = PROBES_AT + 10u * i + 1u;
    var e = probe_data[b].rgb * 0.2820948;
    e += probe_data[b + 1u].rgb * (0.4886025 * n.y);
    e += probe_data[b + 2u].rgb * (0.4886025 * n.z);
    e += probe_data[b + 3u].rgb * (0.4886025 * n.x);
    e += probe_data[b + 4u].rgb * (1.0925484 * n.x * n.y);
    e += probe_data[b + 5u].rgb * (1.0925484 * n.y * n.z);
    e += probe_data[b + 6u].rgb * (0.31539157 * (3.0 * n.z * n.z - 1.0));
    e += probe_data[b + 7u].rgb * (1.0925484 * n.x * n.z);
    e += probe_data[b + 8u].rgb * (0.5462742 * (n.x * n.x - n.y * n.y));
    return max(e, vec3<f32>(0.0));
}

fn sign_not_zero(v: vec2<f32>) -> vec2<f32> {
    return select(vec2<f32>(-1.0), vec2<f32>(1.0), v >= vec2<f32>(0.0));
}

// Unit d onto the octahedron unfolded to [−1, 1]², z the pole.
fn octahedral_encode(d: vec3<f32>) -> vec2<f32> {
    let p = d.xy / max(abs(d.x) + abs(d.y) + abs(d.z), 1e-20);
    if d.z >= 0.0 {
        return p;
    }
    return (vec2<f32>(1.0) - abs(p.yx)) * sign_not_zero(p);
}

// (mean, mean square) distance from probe i towards unit d.
fn probe_distance(i: u32, d: vec3<f32>) -> vec2<f32> {
    let r = u32(probe_data[0].w);
    let uv = (octahedral_encode(d) * 0.5 + 0.5) * f32(r);
    let x = min(u32(max(uv.x, 0.0)), r - 1u);
    let y = min(u32(max(uv.y, 0.0)), r - 1u);
    return probe_visibility[i * r * r + y * r + x];
}

fn probe_valid(i: u32) -> bool {
    return probe_data[PROBES_AT + 10u * i].w > 0.5;
}

fn probe_position(i: u32) -> vec3<f32> {
    return probe_data[PROBES_AT + 10u * i].xyz;
}

// How much probe i is trusted for point p of unit normal n (LightProbes::weight).
fn probe_weight(i: u32, p: vec3<f32>, n: vec3<f32>, bias: f32) -> f32 {
    if !probe_valid(i) {
        return 0.0;
    }
    let to = probe_position(i) - p;
    let dir = select(vec3<f32>(0.0), normalize(to), dot(to, to) > 0.0);
    var w = pow((dot(dir, n) + 1.0) * 0.5, 2.0) + 0.2;
    let lifted = probe_position(i) - (p + n * bias);
    let d = length(lifted);
    let away = select(vec3<f32>(0.0, 1.0, 0.0), -lifted / d, d > 0.0);
    let m = probe_distance(i, away);
    if d > m.x {
        let variance = abs(m.y - m.x * m.x);
        let cheb = variance / max(variance + (d - m.x) * (d - m.x), 1e-12);
        w *= cheb * cheb * cheb;
    }
    if w < 0.2 {
        w *= w * w / 0.04;
    }
    return w;
}

fn grid_min(g: u32) -> vec3<f32> {
    return probe_data[2u + 3u * g].xyz;
}

fn grid_max(g: u32) -> vec3<f32> {
    return probe_data[3u + 3u * g].xyz;
}

fn grid_contains(g: u32, p: vec3<f32>) -> bool {
    return all(p >= grid_min(g)) && all(p <= grid_max(g));
}

fn sample_grid(g: u32, p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let counts = probe_data[4u + 3u * g].xyz;
    let first = u32(probe_data[2u + 3u * g].w);
    let lo = grid_min(g);
    let cell = (grid_max(g) - lo) / counts;
    let bias = PROBE_NORMAL_BIAS * min(cell.x, min(cell.y, cell.z));
    let top = counts - 1.0;
    let f = clamp((p - lo) / cell - 0.5, vec3<f32>(0.0), top);
    let base = min(floor(f), top);
    let alpha = f - base;
    var sum = vec3<f32>(0.0);
    var total = 0.0;
    var plain = vec3<f32>(0.0);
    var plain_total = 0.0;
    for (var k = 0u; k < 8u; k++) {
        let offset = vec3<f32>(f32(k & 1u), f32((k >> 1u) & 1u), f32((k >> 2u) & 1u));
        let c = min(base + offset, top);
        let t = select(1.0 - alpha, alpha, offset > vec3<f32>(0.5));
        let trilinear = t.x * t.y * t.z;
        let i = first + u32(c.x + counts.x * (c.y + counts.y * c.z));
        if !probe_valid(i) || trilinear <= 0.0 {
            continue;
        }
        let e = probe_sh(i, n);
        let w = trilinear * probe_weight(i, p, n, bias);
        sum += e * w;
        total += w;
        plain += e * trilinear;
        plain_total += trilinear;
    }
    if total > 1e-6 {
        return sum / total;
    }
    return select(vec3<f32>(0.0), plain / plain_total, plain_total > 0.0);
}

fn sample_points(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let first = u32(probe_data[0].y);
    let last = min(u32(probe_data[0].z), first + MAX_POINT_PROBES);
    var sum = vec3<f32>(0.0);
    var total = 0.0;
    for (var i = first; i < last; i++) {
        let to = probe_position(i) - p;
        let w = probe_weight(i, p, n, 0.0) / max(dot(to, to), 1e-4);
        sum += probe_sh(i, n) * w;
        total += w;
    }
    return select(vec3<f32>(0.0), sum / total, total > 0.0);
}

// The probes' irradiance at world point p for unit normal n (lux).
fn probe_irradiance(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let grids = u32(probe_data[0].x);
    let no_points = u32(probe_data[0].y) == u32(probe_data[0].z);
    var nearest = 0u;
    var nearest_d = 3.4e38;
    for (var g = 0u; g < grids; g++) {
        if grid_contains(g, p) {
            return sample_grid(g, p, n);
        }
        let q = clamp(p, grid_min(g), grid_max(g));
        let d = dot(q - p, q - p);
        if d < nearest_d {
            nearest_d = d;
            nearest = g;
        }
    }
    if grids > 0u && no_points {
        return sample_grid(nearest, p, n);
    }
    return sample_points(p, n);
}
