// Lightmap pass: the paper's texture stages.
//   albedo   = surface layers(base(uv·T) × base_factor)
//   radiance = lit layers(albedo × (E(uv1) × intensity + E_dynamic) / π) + emissive,
// E optionally darkened by the baked AO channel (the lightmap's alpha) and, with a directional
// lightmap, turned towards the normal-mapped normal; E_dynamic: unshadowed dynamic lights with
// Dot3 bump mapping (the light vector in tangent space · the normal map). The stages are
// written in per material (material_shader.rs); without them this is base × lightmap.
// Without a page, E comes from the irradiance probes (passes/light_probes/sample.wgsl, appended).
// Writes scene-referred radiance into the HDR target; exposure and tone map come later.

const PI: f32 = 3.14159265358979;

// Mirrors DynamicLight in view.rs.
struct DynamicLight {
    // xyz: position; w: 0 directional, 1 point, 2 spot.
    position: vec4<f32>,
    // xyz: unit direction the light travels; w: cos of the spot's outer cone.
    direction: vec4<f32>,
    // rgb: colour × intensity (cd, or lux for directional); w: cos of the inner cone.
    color: vec4<f32>,
    // x: range (0 infinite); y: shadowmask channel of a runtime light, −1 none; z: its first
    // shadow-map layer, −1 none; w: its layers (1, or 6 for a point light's cube).
    params: vec4<f32>,
};

struct View {
    view_proj: mat4x4<f32>,
    camera_pos: vec4<f32>,
    // x: 1 = lightmaps on, 0 = E = π everywhere; y: AO multiplier strength; z: dynamic lights;
    // w: time in seconds.
    flags: vec4<f32>,
    lights: array<DynamicLight, 4>,
    // x: 1 = reflections on; y: surface view (0 shaded, 1 page hue, 2 texel density);
    // z: the density view's reference (texels per metre); w: 1 = normal maps on.
    modes: vec4<f32>,
    shadow_layers: array<ShadowLayer, 24>,
    // x: the comparison's depth bias.
    shadow: vec4<f32>,
};

// Mirrors LayerUniform in passes/shadow/map.rs: world → the layer's clip, and (w) the far of a
// distance map (0: orthographic, clip depth).
struct ShadowLayer {
    view_proj: mat4x4<f32>,
    light: vec4<f32>,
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
    normal_uv_x: vec4<f32>,
    normal_uv_y: vec4<f32>,
    normal_uv_t: vec4<f32>,
    // xy, zw: UV velocities of an animated normal map's two reads.
    normal_scroll: vec4<f32>,
    // xy: UV1 scale onto the lightmap texture (a BC6H page is padded to whole blocks).
    lightmap_uv: vec4<f32>,
    layers: array<Layer, 8>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var shadow_map: texture_depth_2d_array;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;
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

// max(0, n·l) the paper's way: l in the fragment's tangent frame (t, b, n_g) dotted with the
// tangent-space normal `nt` of the normal map; (0, 0, 1) without one gives n_g·l.
fn dot3(l: vec3<f32>, t: vec3<f32>, b: vec3<f32>, ng: vec3<f32>, nt: vec3<f32>) -> f32 {
    return max(dot(nt, vec3<f32>(dot(l, t), dot(l, b), dot(l, ng))), 0.0);
}

// Light `light`'s shadow-map visibility of world point `p` (2×2 PCF through the comparison
// sampler): a point light reads the cube face its direction falls in. 1 outside the map.
fn shadow_visibility(p: vec3<f32>, light: DynamicLight) -> f32 {
    var layer = u32(light.params.z);
    if light.params.w > 1.5 {
        let d = p - light.position.xyz;
        let a = abs(d);
        var face = select(1u, 0u, d.x > 0.0);
        if a.y > a.x && a.y >= a.z {
            face = select(3u, 2u, d.y > 0.0);
        } else if a.z > a.x && a.z > a.y {
            face = select(5u, 4u, d.z > 0.0);
        }
        layer += face;
    }
    let l = view.shadow_layers[min(layer, 23u)];
    let c = l.view_proj * vec4<f32>(p, 1.0);
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if c.w <= 0.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z > 1.0 {
        return 1.0;
    }
    let depth = select(ndc.z, distance(p, l.light.xyz) / l.light.w, l.light.w > 0.0);
    return textureSampleCompareLevel(shadow_map, shadow_sampler, uv, layer, depth - view.shadow.x);
}

// Irradiance from the view's dynamic lights (glTF punctual falloff); a runtime light of mixed
// lighting is shadowed by its channel of the baked shadowmask `mask`.
fn dynamic_irradiance(p: vec3<f32>, t: vec3<f32>, b: vec3<f32>, ng: vec3<f32>, nt: vec3<f32>, mask: vec4<f32>) -> vec3<f32> {
    var e = vec3<f32>(0.0);
    for (var i = 0u; i < u32(view.flags.z); i++) {
        let light = view.lights[i];
        var l = -light.direction.xyz;
        var scale = 1.0;
        if light.position.w > 0.5 {
            let to = light.position.xyz - p;
            let d2 = max(dot(to, to), 1e-12);
            l = to / sqrt(d2);
            scale = 1.0 / d2;
            if light.params.x > 0.0 {
                scale *= clamp(1.0 - pow(sqrt(d2) / light.params.x, 4.0), 0.0, 1.0);
            }
            if light.position.w > 1.5 {
                let cd = dot(light.direction.xyz, -l);
                let k = clamp((cd - light.direction.w) / max(light.color.w - light.direction.w, 1e-3), 0.0, 1.0);
                scale *= k * k;
            }
        }
        if light.params.y >= 0.0 {
            var visible = mask[min(u32(light.params.y), 3u)];
            if light.params.z >= 0.0 {
                // What moves shadows everything and is shadowed: the lower of mask and map.
                visible = min(visible, shadow_visibility(p, light));
            }
            scale *= visible;
        }
        e += light.color.rgb * scale * dot3(l, t, b, ng, nt);
    }
    return e;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let uv_in = select(in.uv0, in.uv1, material.base_uv_set == 1u);
    let base = textureSample(base_tex, base_sampler, transform_uv(material.uv_x, material.uv_y, material.uv_t, uv_in))
        * material.base_factor;
    //@LIGHTMAP
    // The shading frame: geometric normal, tangent, bitangent, tangent-space normal.
    let ng = normalize(in.normal);
    var t = vec3<f32>(0.0);
    var b = vec3<f32>(0.0);
    var nt = vec3<f32>(0.0, 0.0, 1.0);
    //@NORMAL_MAP
    let n = normalize(t * nt.x + b * nt.y + ng * nt.z);
    var c = base.rgb;
    //@SURFACE_LAYERS
    let ao = 1.0 - view.flags.y * (1.0 - lm.a);
    var e = lm.rgb * material.lightmap_intensity * ao;
    // No page (a moving mesh, a material left out of the atlas): the baked probes' light.
    if material.emissive.w < 0.0 && probe_lighting_on() {
        e = probe_irradiance(in.world, n);
    }
    //@DIRECTIONAL
    e = select(vec3<f32>(PI), e, view.flags.x > 0.5) + dynamic_irradiance(in.world, t, b, ng, nt, mask);
    c = c * e / PI;
    //@LIT_LAYERS
    //@REFLECTION
    // Atlas views: a false colour as the albedo, lit by the lightmap alone.
    let mode = u32(view.modes.y + 0.5);
    if mode == 1u {
        c = page_hue(material.emissive.w) * e / PI;
    } else if mode == 2u {
        c = density_heat(texel_density(in.uv1, in.world) / max(view.modes.z, 1e-6)) * e / PI;
    }
    let emissive = select(material.emissive.rgb, vec3<f32>(0.0), mode != 0u);
    // Every sample is taken above, in uniform control flow.
    if material.alpha_cutoff >= 0.0 && base.a < material.alpha_cutoff {
        discard;
    }
    let alpha = select(1.0, base.a, material.blend == 1u);
    return vec4<f32>(c + emissive, alpha);
}

fn hue(h: f32) -> vec3<f32> {
    let k = fract(h + vec3<f32>(0.0, 2.0 / 3.0, 1.0 / 3.0)) * 6.0;
    return clamp(abs(k - 3.0) - 1.0, vec3<f32>(0.0), vec3<f32>(1.0));
}

// Page i's hue by the golden ratio, so neighbouring pages differ; grey without a page.
fn page_hue(page: f32) -> vec3<f32> {
    return select(vec3<f32>(0.5), hue(fract(page * 0.618034)), page >= 0.0);
}

// Lightmap texels per metre of surface here.
fn texel_density(uv1: vec2<f32>, world: vec3<f32>) -> f32 {
    let texels = uv1 * material.lightmap_uv.xy * vec2<f32>(textureDimensions(lightmap_tex));
    let du = length(dpdx(texels)) + length(dpdy(texels));
    let dw = length(dpdx(world)) + length(dpdy(world));
    return du / max(dw, 1e-9);
}

// log2 of density / reference: −2 (blue) … 0 (green) … +2 (red).
fn density_heat(ratio: f32) -> vec3<f32> {
    let x = clamp(log2(max(ratio, 1e-6)) * 0.25 + 0.5, 0.0, 1.0);
    return hue((1.0 - x) * 2.0 / 3.0);
}
