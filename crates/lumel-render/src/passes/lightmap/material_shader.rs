//! The lightmap pass's fragment code per material: the paper's texture stages (figure 10),
//! Dot3 normal mapping (figure 13) and directional lightmaps compiled into straight-line WGSL, so a stage that is not
//! there costs nothing and a stage that is costs only its own samples and arithmetic. The
//! generated source is the key of the pipeline cache: materials with stacks of the same shape
//! (ops, mask sources, UV sets, stages) share one shader; their numbers (factors, UV
//! transforms, strengths, height bands) live in the material's uniform.
//!
//! The formulas are those of [`lumel_scene::evaluate_layers`], the CPU reference.

use crate::passes::lightmap::interface::{
    LayerUniform, LightmapFetch, FIRST_LAYER_BINDING, MAX_LAYER_TEXTURES, PROBE_BINDING,
};
use lumel_scene::{LayerOp, LayerStage, MaskSource, Material, MaterialLayer, TextureRef, MAX_LAYERS};
use std::fmt::Write;

const TEMPLATE: &str = concat!(include_str!("shader.wgsl"), include_str!("../light_probes/sample.wgsl"));

/// The reflection stage: r = reflect(−v, n), box-projected when the probe has a box, the cube
/// read at mip roughness × last mip, mixed in by Schlick's Fresnel with F0 = reflectivity.
const REFLECTION: &str = "    {
        let v = normalize(view.camera_pos.xyz - in.world);
        var r = reflect(-v, n);
        if probe.box_min.w > 0.5 {
            let rs = select(r, vec3<f32>(1e-6), abs(r) < vec3<f32>(1e-6));
            let far = max((probe.box_max.xyz - in.world) / rs, (probe.box_min.xyz - in.world) / rs);
            r = in.world + r * min(min(far.x, far.y), far.z) - probe.position.xyz;
        }
        let env = textureSampleLevel(probe_cube, probe_sampler, r, probe.params.y * probe.position.w).rgb;
        let f0 = clamp(probe.params.x, 0.0, 1.0);
        let f = f0 + (1.0 - f0) * pow(1.0 - clamp(dot(n, v), 0.0, 1.0), 5.0);
        c = mix(c, env, f * view.modes.x);
    }
";

/// What a texture binding after the lightmap holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureSlot {
    /// A scene texture (layer, mask or normal map).
    Scene(usize),
    /// The lightmap page's dominant-direction page.
    LightmapDirection,
    /// The lightmap page's AO channel, when the page texture has no alpha for it.
    LightmapAo,
    /// The lightmap page's shadowmask (mixed lighting).
    Shadowmask,
}

/// The `//@LIGHTMAP` stage: `let lm = …` and the shadowmask, `let mask = …` (all lit without one).
fn lightmap_code(
    fetch: LightmapFetch,
    shadowmask: bool,
    textures: &mut Vec<TextureSlot>,
) -> Result<String, LayerError> {
    let mask = match shadowmask {
        true => format!(
            "    let mask = textureSample(layer_tex_{}, lightmap_sampler, in.uv1);\n",
            slot(TextureSlot::Shadowmask, textures)?
        ),
        false => "    let mask = vec4<f32>(1.0);\n".into(),
    };
    Ok(lightmap_fetch(fetch, textures)? + &mask)
}

/// `let lm = …`: the page as `fetch` reads it.
fn lightmap_fetch(fetch: LightmapFetch, textures: &mut Vec<TextureSlot>) -> Result<String, LayerError> {
    let ao = |on: bool, textures: &mut Vec<TextureSlot>| -> Result<String, LayerError> {
        Ok(match on {
            true => format!(
                "textureSample(layer_tex_{}, lightmap_sampler, in.uv1).r",
                slot(TextureSlot::LightmapAo, textures)?
            ),
            false => "1.0".into(),
        })
    };
    Ok(match fetch {
        LightmapFetch::Float => "    let lm = textureSample(lightmap_tex, lightmap_sampler, in.uv1);\n".into(),
        LightmapFetch::Bc6h { ao: on } => format!(
            "    let lm = vec4<f32>(textureSample(lightmap_tex, lightmap_sampler, in.uv1 * material.lightmap_uv.xy).rgb, {});\n",
            ao(on, textures)?
        ),
        LightmapFetch::Rgbm { ao: on } => format!(
            "    let lm_rgbm = textureSample(lightmap_tex, lightmap_sampler, in.uv1);\n    let lm = vec4<f32>(lm_rgbm.rgb * lm_rgbm.a, {});\n",
            ao(on, textures)?
        ),
    })
}

/// A material's stages as the shader needs them.
#[derive(Clone, Debug, Default)]
pub struct LayerProgram {
    /// The fragment shader's source: the template with the stages written in.
    pub source: String,
    /// What each binding from [`FIRST_LAYER_BINDING`] on holds, in binding order.
    pub textures: Vec<TextureSlot>,
    /// The layers' numbers for the material's uniform, in stack order.
    pub uniforms: [LayerUniform; MAX_LAYERS],
    /// The reflection stage is in (binds a probe at [`PROBE_BINDING`]).
    pub reflective: bool,
}

fn columns(t: &TextureRef) -> [[f32; 4]; 3] {
    t.transform.matrix().map(|c| [c[0], c[1], c[2], 0.0])
}

/// Why a material's stages do not fit one shader.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum LayerError {
    /// More layers than a material holds.
    #[error("{layers} layers, at most {max}")]
    TooManyLayers {
        /// The material's layers.
        layers: usize,
        /// The most a material holds.
        max: usize,
    },
    /// More distinct textures than the stages may bind.
    #[error("more than {max} distinct layer, mask and normal textures")]
    TooManyTextures {
        /// The most the stages may bind.
        max: usize,
    },
}

/// Compiles `material`'s stages: its normal map (Dot3, tangent frame from the vertices), its
/// page's directional data when `directional`, its layer stack, its reflection when it has
/// reflectivity and `probe` (one is bound). Fails on more stages or textures than it holds.
pub fn compile(material: &Material, directional: bool, probe: bool) -> Result<LayerProgram, LayerError> {
    compile_with(material, directional, probe, LightmapFetch::Float, false)
}

/// [`compile`] for a lightmap page read as `fetch` says, with a `shadowmask` or not.
pub fn compile_with(
    material: &Material,
    directional: bool,
    probe: bool,
    fetch: LightmapFetch,
    shadowmask: bool,
) -> Result<LayerProgram, LayerError> {
    let layers = &material.layers;
    if layers.len() > MAX_LAYERS {
        return Err(LayerError::TooManyLayers { layers: layers.len(), max: MAX_LAYERS });
    }
    let mut program = LayerProgram::default();
    let lightmap = lightmap_code(fetch, shadowmask, &mut program.textures)?;
    let mut normal = String::new();
    if let Some(t) = &material.normal_texture {
        let k = slot(TextureSlot::Scene(t.texture), &mut program.textures)?;
        let uv = uv_of(t.tex_coord);
        let uvn =
            format!("transform_uv(material.normal_uv_x, material.normal_uv_y, material.normal_uv_t, {uv})");
        if material.normal_scroll.is_some() {
            // Two scrolled reads, whiteout-blended: (a.xy + b.xy, a.z · b.z).
            writeln!(
                normal,
                "    let nuv = {uvn};
    let na = textureSample(layer_tex_{k}, base_sampler, nuv + material.normal_scroll.xy * view.flags.w).xyz * 2.0 - 1.0;
    let nb = textureSample(layer_tex_{k}, base_sampler, nuv + material.normal_scroll.zw * view.flags.w).xyz * 2.0 - 1.0;
    let nm = vec3<f32>(na.xy + nb.xy, na.z * nb.z);"
            )
            .unwrap();
        } else {
            writeln!(
                normal,
                "    let nm = textureSample(layer_tex_{k}, base_sampler, {uvn}).xyz * 2.0 - 1.0;"
            )
            .unwrap();
        }
        // Gram-Schmidt against the interpolated normal; no tangent, no normal mapping.
        normal.push_str(concat!(
            "    let has_tangent = dot(in.tangent.xyz, in.tangent.xyz) > 1e-12;
",
            "    let tt = in.tangent.xyz - ng * dot(ng, in.tangent.xyz);
",
            "    t = select(vec3<f32>(0.0), normalize(tt), has_tangent && dot(tt, tt) > 1e-12);
",
            "    b = cross(ng, t) * select(1.0, -1.0, in.tangent.w < 0.0);
",
            "    nt = select(vec3<f32>(0.0, 0.0, 1.0), normalize(nm), dot(t, t) > 0.0 && dot(nm, nm) > 1e-12 && view.modes.w > 0.5);
",
        ));
    }
    let mut direction = String::new();
    if directional {
        let k = slot(TextureSlot::LightmapDirection, &mut program.textures)?;
        // lumel_scene::directional_irradiance, read with the lightmap's own sampler.
        writeln!(direction, "    let dir = textureSample(layer_tex_{k}, lightmap_sampler, in.uv1);").unwrap();
        direction.push_str(concat!(
            "    let d = dir.xyz / max(length(dir.xyz), 1e-6);
",
            "    let ratio = max(dot(n, d), 0.0) / max(dot(ng, d), 0.05);
",
            "    e = e * (1.0 + (ratio - 1.0) * clamp(dir.w, 0.0, 1.0));
",
        ));
    }
    let (mut surface, mut lit) = (String::new(), String::new());
    for (i, layer) in layers.iter().enumerate() {
        let u = &mut program.uniforms[i];
        u.factor = layer.factor.to_array();
        u.band[3] = layer.strength;
        let tex = match &layer.texture {
            Some(t) => {
                u.uv = columns(t);
                Some((slot(TextureSlot::Scene(t.texture), &mut program.textures)?, t.tex_coord))
            }
            None => None,
        };
        let mask = match &layer.mask.source {
            MaskSource::Texture { texture, channel } => {
                u.mask_uv = columns(texture);
                Some((
                    slot(TextureSlot::Scene(texture.texture), &mut program.textures)?,
                    texture.tex_coord,
                    *channel,
                ))
            }
            MaskSource::HeightBand { axis, min, max, falloff } => {
                u.band_axis = axis.extend(0.0).to_array();
                (u.band[0], u.band[1], u.band[2]) = (*min, *max, *falloff);
                None
            }
            _ => None,
        };
        let out = if layer.stage == LayerStage::Surface { &mut surface } else { &mut lit };
        stage_code(out, i, layer, tex, mask);
    }
    let mut bindings = String::new();
    for k in 0..program.textures.len() {
        let b = FIRST_LAYER_BINDING as usize + k;
        writeln!(bindings, "@group(1) @binding({b}) var layer_tex_{k}: texture_2d<f32>;").unwrap();
    }
    program.reflective = probe && material.reflectivity > 0.0;
    let reflection = if program.reflective {
        let b = PROBE_BINDING;
        bindings.push_str("struct Probe { position: vec4<f32>, box_min: vec4<f32>, box_max: vec4<f32>, params: vec4<f32> };\n");
        writeln!(bindings, "@group(1) @binding({b}) var<uniform> probe: Probe;").unwrap();
        writeln!(bindings, "@group(1) @binding({}) var probe_cube: texture_cube<f32>;", b + 1).unwrap();
        writeln!(bindings, "@group(1) @binding({}) var probe_sampler: sampler;", b + 2).unwrap();
        REFLECTION
    } else {
        ""
    };
    program.source = TEMPLATE
        .replace("//@LAYER_BINDINGS\n", &bindings)
        .replace("    //@LIGHTMAP\n", &lightmap)
        .replace("    //@NORMAL_MAP\n", &normal)
        .replace("    //@DIRECTIONAL\n", &direction)
        .replace("    //@SURFACE_LAYERS\n", &surface)
        .replace("    //@LIT_LAYERS\n", &lit)
        .replace("    //@REFLECTION\n", reflection);
    Ok(program)
}

/// The binding of `texture`, shared by the stages that read it.
fn slot(texture: TextureSlot, textures: &mut Vec<TextureSlot>) -> Result<usize, LayerError> {
    if let Some(i) = textures.iter().position(|&t| t == texture) {
        return Ok(i);
    }
    if textures.len() == MAX_LAYER_TEXTURES {
        return Err(LayerError::TooManyTextures { max: MAX_LAYER_TEXTURES });
    }
    textures.push(texture);
    Ok(textures.len() - 1)
}

fn uv_of(set: u32) -> &'static str {
    if set == 1 {
        "in.uv1"
    } else {
        "in.uv0"
    }
}

/// One stage: `c = mix(c, max(op(c, t), 0), m')` on the variable `c`.
fn stage_code(
    out: &mut String,
    i: usize,
    layer: &MaterialLayer,
    tex: Option<(usize, u32)>,
    mask: Option<(usize, u32, u8)>,
) {
    let l = format!("material.layers[{i}]");
    out.push_str("    {\n");
    match tex {
        Some((k, set)) => writeln!(
            out,
            "        let t = {l}.factor * textureSample(layer_tex_{k}, base_sampler, transform_uv({l}.uv_x, {l}.uv_y, {l}.uv_t, {}));",
            uv_of(set)
        ),
        None => writeln!(out, "        let t = {l}.factor;"),
    }
    .unwrap();
    let raw = match (&layer.mask.source, mask) {
        (MaskSource::Texture { .. }, Some((k, set, ch))) => format!(
            "textureSample(layer_tex_{k}, base_sampler, transform_uv({l}.mask_uv_x, {l}.mask_uv_y, {l}.mask_uv_t, {}))[{}]",
            uv_of(set),
            ch.min(3)
        ),
        (MaskSource::One, _) | (MaskSource::Texture { .. }, None) => "1.0".into(),
        (MaskSource::LayerAlpha, _) => "t.a".into(),
        (MaskSource::VertexColor { channel }, _) => format!("in.color[{}]", channel.min(&3)),
        (MaskSource::Ao, _) => "lm.a".into(),
        (MaskSource::HeightBand { .. }, _) => {
            format!("height_band(dot({l}.band_axis.xyz, in.world), {l}.band.x, {l}.band.y, {l}.band.z)")
        }
    };
    let raw = if layer.mask.invert { format!("1.0 - {raw}") } else { raw };
    writeln!(out, "        let m = clamp({l}.band.w * ({raw}), 0.0, 1.0);").unwrap();
    let (op, weight) = match layer.op {
        LayerOp::Modulate => ("c * t.rgb", "m"),
        LayerOp::Modulate2x => ("2.0 * c * t.rgb", "m"),
        LayerOp::Add => ("c + t.rgb", "m"),
        LayerOp::AddSigned => ("c + t.rgb - vec3<f32>(0.5)", "m"),
        LayerOp::Subtract => ("c - t.rgb", "m"),
        LayerOp::ReplaceByAlpha => ("t.rgb", "m * t.a"),
        LayerOp::LerpByMask => ("t.rgb", "m"),
    };
    writeln!(out, "        c = mix(c, max({op}, vec3<f32>(0.0)), {weight});").unwrap();
    out.push_str("    }\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec3, Vec4};
    use lumel_scene::{LayerMask, UvTransform};

    fn tex(i: usize) -> Option<TextureRef> {
        Some(TextureRef { texture: i, tex_coord: 0, transform: UvTransform::default() })
    }

    #[test]
    fn stacks_of_one_shape_share_a_source_and_textures_are_bound_once() {
        let layer = |factor: f32, t: usize| MaterialLayer {
            op: LayerOp::ReplaceByAlpha,
            texture: tex(t),
            factor: Vec4::splat(factor),
            mask: LayerMask { source: MaskSource::Ao, invert: true },
            ..Default::default()
        };
        let a = Material { layers: vec![layer(0.5, 3), layer(1.0, 3)], ..Default::default() };
        let b = Material { layers: vec![layer(0.9, 7), layer(0.2, 7)], ..Default::default() };
        let (pa, pb) = (compile(&a, false, false).unwrap(), compile(&b, false, false).unwrap());
        assert_eq!(pa.source, pb.source);
        assert_eq!((pa.textures, pb.textures), (vec![TextureSlot::Scene(3)], vec![TextureSlot::Scene(7)]));
        assert_eq!(pa.uniforms[1].factor, [1.0; 4]);
        assert!(pa.source.contains("1.0 - lm.a") && pa.source.contains("m * t.a"));
        let plain = compile(&Material::default(), false, false).unwrap();
        assert!(!plain.source.contains("layer_tex") && !plain.source.contains("//@"));
    }

    #[test]
    fn only_reflective_materials_with_a_probe_get_the_reflection_stage() {
        let plain = compile(&Material::default(), false, false).unwrap();
        assert_eq!(compile(&Material::default(), false, true).unwrap().source, plain.source);
        let shiny = Material { reflectivity: 0.5, ..Default::default() };
        assert_eq!(compile(&shiny, false, false).unwrap().source, plain.source);
        let p = compile(&shiny, false, true).unwrap();
        assert!(p.reflective && p.source.contains("texture_cube") && !p.source.contains("//@"));
        assert!(!plain.source.contains("probe_cube"));
    }

    #[test]
    fn limits_are_errors() {
        let many = Material { layers: vec![MaterialLayer::default(); MAX_LAYERS + 1], ..Default::default() };
        let e = compile(&many, false, false).unwrap_err();
        assert_eq!(e, LayerError::TooManyLayers { layers: many.layers.len(), max: MAX_LAYERS });
        assert!(e.to_string().contains("at most"));
        let band = MaterialLayer {
            mask: LayerMask {
                source: MaskSource::HeightBand { axis: Vec3::Y, min: 1.0, max: 2.0, falloff: 0.5 },
                invert: false,
            },
            ..Default::default()
        };
        let p = compile(&Material { layers: vec![band], ..Default::default() }, false, false).unwrap();
        assert_eq!(p.uniforms[0].band, [1.0, 2.0, 0.5, 1.0]);
    }
}
