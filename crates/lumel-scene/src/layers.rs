//! Multi-texture materials: the paper's stage pipeline ("texturas múltiples", figures 10–12).
//!
//! A material's [`MaterialLayer`]s are applied in order, each taking the colour so far and
//! its own texture. For layer i at a fragment:
//!
//! - t = factor · sample(texture, uv), or t = factor when the layer has no texture;
//! - mask: [`MaskSource`] read at the fragment, then mask = 1 − mask when `invert`;
//! - m = clamp(strength · mask, 0, 1);
//! - c' = mix(c, op(c, t), m'), where op and m' are
//!
//! | op | op(c, t) | m' |
//! |---|---|---|
//! | Modulate | c · t.rgb | m |
//! | Modulate2x | 2 · c · t.rgb | m |
//! | Add | c + t.rgb | m |
//! | AddSigned | c + t.rgb − 0.5 | m |
//! | Subtract | c − t.rgb | m |
//! | ReplaceByAlpha | t.rgb | m · t.a (the paper's ice: substitution guided by alpha) |
//! | LerpByMask | t.rgb | m |
//!
//! and every op(c, t) is clamped below at 0 (Subtract's max(c − t, 0) is that rule; nothing
//! is clamped above: a lit colour is HDR).
//!
//! [`LayerStage::Surface`] layers act on the albedo before it is multiplied by the lightmap,
//! [`LayerStage::Lit`] layers on the lit colour after (the paper's strict order). Texture
//! samples are linear RGBA (sRGB textures decoded before filtering). [`evaluate_layers`] is
//! the reference the renderer's shader is tested against and what the baker uses for albedo.

use crate::texture_ref::TextureRef;
use crate::ValidationError;
use glam::{Vec3, Vec4};

/// Most layers a material may have (the shader's fixed stage count).
pub const MAX_LAYERS: usize = 8;

/// One stage of a material's layer stack (see the module's table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialLayer {
    /// How t combines with the colour so far.
    pub op: LayerOp,
    /// The layer's texture; `None`: t is `factor` alone.
    pub texture: Option<TextureRef>,
    /// Linear RGBA factor multiplied with the texture sample (or used alone).
    pub factor: Vec4,
    /// Where the layer applies, and how much.
    pub mask: LayerMask,
    /// Multiplies the mask; the product is clamped to [0, 1].
    pub strength: f32,
    /// Before or after the lightmap.
    pub stage: LayerStage,
}

impl Default for MaterialLayer {
    fn default() -> Self {
        Self {
            op: LayerOp::Modulate,
            texture: None,
            factor: Vec4::ONE,
            mask: LayerMask::default(),
            strength: 1.0,
            stage: LayerStage::Surface,
        }
    }
}

/// How a layer combines the colour so far (c) with its own colour (t).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LayerOp {
    /// c · t.rgb.
    Modulate,
    /// 2 · c · t.rgb.
    Modulate2x,
    /// c + t.rgb.
    Add,
    /// c + t.rgb − 0.5.
    AddSigned,
    /// max(c − t.rgb, 0).
    Subtract,
    /// t.rgb, the mask multiplied by t.a.
    ReplaceByAlpha,
    /// t.rgb.
    LerpByMask,
}

impl LayerOp {
    /// Every op, in declaration order.
    pub const ALL: [LayerOp; 7] = [
        LayerOp::Modulate,
        LayerOp::Modulate2x,
        LayerOp::Add,
        LayerOp::AddSigned,
        LayerOp::Subtract,
        LayerOp::ReplaceByAlpha,
        LayerOp::LerpByMask,
    ];

    /// The kebab-case name files use (`replace-by-alpha`).
    pub fn name(self) -> &'static str {
        match self {
            LayerOp::Modulate => "modulate",
            LayerOp::Modulate2x => "modulate-2x",
            LayerOp::Add => "add",
            LayerOp::AddSigned => "add-signed",
            LayerOp::Subtract => "subtract",
            LayerOp::ReplaceByAlpha => "replace-by-alpha",
            LayerOp::LerpByMask => "lerp-by-mask",
        }
    }

    /// The op [`LayerOp::name`] calls `name`.
    pub fn from_name(name: &str) -> Option<LayerOp> {
        Self::ALL.into_iter().find(|op| op.name() == name)
    }
}

/// Where in the shading a layer applies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LayerStage {
    /// On the albedo, before × lightmap.
    #[default]
    Surface,
    /// On the lit colour, after × lightmap: the paper's strict order.
    Lit,
}

impl LayerStage {
    /// The name files use (`surface`, `lit`).
    pub fn name(self) -> &'static str {
        match self {
            LayerStage::Surface => "surface",
            LayerStage::Lit => "lit",
        }
    }

    /// The stage [`LayerStage::name`] calls `name`.
    pub fn from_name(name: &str) -> Option<LayerStage> {
        [LayerStage::Surface, LayerStage::Lit].into_iter().find(|s| s.name() == name)
    }
}

/// A layer's mask: where it applies, in [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LayerMask {
    /// Where the value comes from.
    pub source: MaskSource,
    /// Use 1 − the value.
    pub invert: bool,
}

/// Where a layer's mask comes from; every source gives a value in [0, 1] for sane inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum MaskSource {
    /// The whole surface.
    #[default]
    One,
    /// The layer's own t.a.
    LayerAlpha,
    /// One channel (0..=3: r, g, b, a) of a texture, linear.
    Texture {
        /// The mask texture (linear).
        texture: TextureRef,
        /// 0..=3: r, g, b, a.
        channel: u8,
    },
    /// One channel of the mesh's vertex colour (glTF COLOR_0; 1 when the mesh has none).
    VertexColor {
        /// 0..=3: r, g, b, a.
        channel: u8,
    },
    /// The baked AO of the material's lightmap page at the fragment's UV1 (1 when absent).
    Ao,
    /// A band of heights h = axis · p (world position, `axis` unit): 1 in [min, max], linear
    /// ramps to 0 over `falloff` on either side (0: hard edges).
    HeightBand {
        /// Unit direction heights are measured along.
        axis: Vec3,
        /// Lowest height of full mask, metres.
        min: f32,
        /// Highest height of full mask, metres.
        max: f32,
        /// Width of each ramp, metres.
        falloff: f32,
    },
}

impl MaskSource {
    /// The kebab-case name files use (`height-band`).
    pub fn name(&self) -> &'static str {
        match self {
            MaskSource::One => "one",
            MaskSource::LayerAlpha => "layer-alpha",
            MaskSource::Texture { .. } => "texture",
            MaskSource::VertexColor { .. } => "vertex-color",
            MaskSource::Ao => "ao",
            MaskSource::HeightBand { .. } => "height-band",
        }
    }
}

/// The fragment's inputs to [`evaluate_layers`]. Layer indices are into the whole stack.
pub struct LayerInputs<'a> {
    /// Linear RGBA sample of layer i's texture at the fragment, before the factor; only
    /// called for layers that have a texture.
    pub sample: &'a dyn Fn(usize) -> Vec4,
    /// Linear RGBA sample of layer i's mask texture; only called for texture masks.
    pub mask_sample: &'a dyn Fn(usize) -> Vec4,
    /// The mesh's vertex colour, interpolated (`Vec4::ONE` when it has none).
    pub vertex_color: Vec4,
    /// Baked AO at the fragment (1 when the page has none).
    pub ao: f32,
    /// World position.
    pub position: Vec3,
}

fn white(_: usize) -> Vec4 {
    Vec4::ONE
}

impl LayerInputs<'static> {
    /// Inputs at `position` with white textures, white vertex colour and no occlusion.
    pub fn at(position: Vec3) -> Self {
        LayerInputs { sample: &white, mask_sample: &white, vertex_color: Vec4::ONE, ao: 1.0, position }
    }
}

/// Applies the layers of `stage`, in order, to `base` (the albedo for
/// [`LayerStage::Surface`], the lit colour for [`LayerStage::Lit`]).
pub fn evaluate_layers(
    base: Vec3,
    layers: &[MaterialLayer],
    stage: LayerStage,
    inputs: &LayerInputs,
) -> Vec3 {
    let mut c = base;
    for (i, layer) in layers.iter().enumerate().filter(|(_, l)| l.stage == stage) {
        let t = match layer.texture {
            Some(_) => layer.factor * (inputs.sample)(i),
            None => layer.factor,
        };
        let m = layer_mask(layer, i, t, inputs);
        let (op, m) = apply_op(layer.op, c, t, m);
        c = c.lerp(op.max(Vec3::ZERO), m);
    }
    c
}

/// m = clamp(strength · mask, 0, 1), the mask inverted first when asked.
fn layer_mask(layer: &MaterialLayer, i: usize, t: Vec4, inputs: &LayerInputs) -> f32 {
    let raw = match layer.mask.source {
        MaskSource::One => 1.0,
        MaskSource::LayerAlpha => t.w,
        MaskSource::Texture { channel, .. } => channel_of((inputs.mask_sample)(i), channel),
        MaskSource::VertexColor { channel } => channel_of(inputs.vertex_color, channel),
        MaskSource::Ao => inputs.ao,
        MaskSource::HeightBand { axis, min, max, falloff } => {
            height_band(axis.dot(inputs.position), min, max, falloff)
        }
    };
    let mask = if layer.mask.invert { 1.0 - raw } else { raw };
    (layer.strength * mask).clamp(0.0, 1.0)
}

/// op(c, t) before the clamp at 0, and the blend weight m'.
fn apply_op(op: LayerOp, c: Vec3, t: Vec4, m: f32) -> (Vec3, f32) {
    let rgb = t.truncate();
    match op {
        LayerOp::Modulate => (c * rgb, m),
        LayerOp::Modulate2x => (2.0 * c * rgb, m),
        LayerOp::Add => (c + rgb, m),
        LayerOp::AddSigned => (c + rgb - Vec3::splat(0.5), m),
        LayerOp::Subtract => (c - rgb, m),
        LayerOp::ReplaceByAlpha => (rgb, m * t.w),
        LayerOp::LerpByMask => (rgb, m),
    }
}

fn channel_of(v: Vec4, channel: u8) -> f32 {
    v.to_array().get(channel as usize).copied().unwrap_or(0.0)
}

/// The trapezoid of [`MaskSource::HeightBand`] at height `h`.
pub fn height_band(h: f32, min: f32, max: f32, falloff: f32) -> f32 {
    if falloff > 0.0 {
        ((h - (min - falloff)) / falloff).min((max + falloff - h) / falloff).clamp(0.0, 1.0)
    } else {
        (min <= h && h <= max) as u8 as f32
    }
}

impl MaterialLayer {
    /// Checks the layer against a scene with `textures` textures.
    pub fn validate(&self, textures: usize) -> Result<(), ValidationError> {
        let check_tex = |t: &TextureRef, what: &str| -> Result<(), ValidationError> {
            if t.texture >= textures {
                return Err(format!("{what} {} is out of range of {textures} textures", t.texture).into());
            }
            if t.tex_coord > 1 {
                return Err(format!("{what} texCoord {} is not 0 or 1", t.tex_coord).into());
            }
            let tt = &t.transform;
            if !(tt.offset.is_finite() && tt.scale.is_finite() && tt.rotation.is_finite()) {
                return Err(format!("{what} has a non-finite UV transform").into());
            }
            Ok(())
        };
        if let Some(t) = &self.texture {
            check_tex(t, "texture")?;
        }
        if !self.factor.is_finite() {
            return Err(format!("factor {} is not finite", self.factor).into());
        }
        if !self.strength.is_finite() {
            return Err(format!("strength {} is not finite", self.strength).into());
        }
        let channel = |c: u8| match c {
            0..=3 => Ok(()),
            _ => Err(ValidationError(format!("mask channel {c} is not 0..3"))),
        };
        match &self.mask.source {
            MaskSource::Texture { texture, channel: c } => {
                check_tex(texture, "mask texture")?;
                channel(*c)?;
            }
            MaskSource::VertexColor { channel: c } => channel(*c)?,
            MaskSource::HeightBand { axis, min, max, falloff } => {
                if !(axis.is_finite() && min.is_finite() && max.is_finite() && falloff.is_finite()) {
                    return Err("height-band mask has a non-finite axis, min, max or falloff".into());
                }
                if axis.length_squared() == 0.0 {
                    return Err("height-band mask axis is zero".into());
                }
                if *falloff < 0.0 {
                    return Err(format!("height-band mask falloff {falloff} is negative").into());
                }
                if min > max {
                    return Err(format!("height-band mask min {min} is above max {max}").into());
                }
            }
            MaskSource::One | MaskSource::LayerAlpha | MaskSource::Ao => {}
        }
        Ok(())
    }
}

/// Checks a material's layer stack: at most [`MAX_LAYERS`], each layer valid. The message
/// names the layer (`layer 2: …`).
pub fn validate_layers(layers: &[MaterialLayer], textures: usize) -> Result<(), ValidationError> {
    if layers.len() > MAX_LAYERS {
        return Err(format!("{} layers, more than the {MAX_LAYERS} allowed", layers.len()).into());
    }
    for (i, l) in layers.iter().enumerate() {
        l.validate(textures).map_err(|e| ValidationError(format!("layer {i}: {e}")))?;
    }
    Ok(())
}
