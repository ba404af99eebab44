//! Material layers: `evaluate_layers` against hand-computed values for every op and mask
//! source, validation, and the LUMEL_material_layers glTF round trip and its errors.

mod common;

use glam::{Vec2, Vec3, Vec4};
use lumel_io::gltf::export::write_glb;
use lumel_scene::*;

const C: Vec3 = Vec3::new(0.5, 0.4, 0.2);

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= 1e-6
}

fn layer(op: LayerOp, factor: Vec4) -> MaterialLayer {
    MaterialLayer { op, factor, ..Default::default() }
}

fn eval(layers: &[MaterialLayer], inputs: &LayerInputs) -> Vec3 {
    evaluate_layers(C, layers, LayerStage::Surface, inputs)
}

fn check(layers: &[MaterialLayer], inputs: &LayerInputs, want: Vec3) {
    let got = eval(layers, inputs);
    assert!(close(got, want), "{layers:?}: got {got}, want {want}");
}

#[test]
fn every_op_by_hand() {
    let at = LayerInputs::at(Vec3::ZERO);
    let t = Vec4::new(0.6, 0.5, 1.0, 0.5);
    check(&[layer(LayerOp::Modulate, t)], &at, Vec3::new(0.3, 0.2, 0.2));
    check(&[layer(LayerOp::Modulate2x, t)], &at, Vec3::new(0.6, 0.4, 0.4));
    check(&[layer(LayerOp::Add, t)], &at, Vec3::new(1.1, 0.9, 1.2));
    check(&[layer(LayerOp::AddSigned, t)], &at, Vec3::new(0.6, 0.4, 0.7));
    // c − t = (0.3, −0.1, 0.1): clamped at 0.
    check(&[layer(LayerOp::Subtract, Vec4::new(0.2, 0.5, 0.1, 1.0))], &at, Vec3::new(0.3, 0.0, 0.1));
    // m' = m · t.a = 0.5: halfway to t.rgb.
    check(&[layer(LayerOp::ReplaceByAlpha, t)], &at, Vec3::new(0.55, 0.45, 0.6));
    check(&[layer(LayerOp::ReplaceByAlpha, t.truncate().extend(1.0))], &at, t.truncate());
    check(&[layer(LayerOp::ReplaceByAlpha, t.truncate().extend(0.0))], &at, C);
    // LerpByMask ignores t.a: full mask gives t.rgb.
    check(&[layer(LayerOp::LerpByMask, t)], &at, t.truncate());
    let quarter = MaterialLayer { strength: 0.25, ..layer(LayerOp::LerpByMask, t) };
    check(&[quarter], &at, Vec3::new(0.525, 0.425, 0.4));
    // AddSigned below zero is clamped: 0.5 + 0.1 − 0.5 … and 0.2 + 0.1 − 0.5 < 0.
    check(&[layer(LayerOp::AddSigned, Vec4::splat(0.1))], &at, Vec3::new(0.1, 0.0, 0.0));
    // A lit colour is not clamped above.
    let lit = MaterialLayer { stage: LayerStage::Lit, ..layer(LayerOp::Modulate2x, Vec4::splat(4.0)) };
    let got = evaluate_layers(Vec3::splat(3.0), &[lit], LayerStage::Lit, &at);
    assert!(close(got, Vec3::splat(24.0)), "{got}");
}

#[test]
fn texture_sample_times_factor_and_order() {
    let tex = TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() };
    let sample = |i: usize| if i == 0 { Vec4::new(0.5, 1.0, 0.25, 1.0) } else { Vec4::splat(9.0) };
    let inputs = LayerInputs { sample: &sample, ..LayerInputs::at(Vec3::ZERO) };
    let textured =
        MaterialLayer { texture: Some(tex), ..layer(LayerOp::Modulate, Vec4::new(2.0, 1.0, 1.0, 1.0)) };
    check(&[textured], &inputs, Vec3::new(0.5, 0.4, 0.05));
    // Layers apply in order: ×0.5 then +0.1, and the other way round.
    let (half, tenth) = (layer(LayerOp::Modulate, Vec4::splat(0.5)), layer(LayerOp::Add, Vec4::splat(0.1)));
    check(&[half, tenth], &inputs, C * 0.5 + 0.1);
    check(&[tenth, half], &inputs, (C + 0.1) * 0.5);
}

#[test]
fn stages_filter_and_keep_stack_indices() {
    let tex = Some(TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() });
    let lit = MaterialLayer { stage: LayerStage::Lit, texture: tex, ..layer(LayerOp::Modulate, Vec4::ONE) };
    let surface = MaterialLayer { texture: tex, ..layer(LayerOp::Modulate, Vec4::ONE) };
    // Layer i's sample is i + 1: the surface layer (index 1) must be asked for index 1.
    let sample = |i: usize| Vec4::splat(i as f32 + 1.0);
    let inputs = LayerInputs { sample: &sample, ..LayerInputs::at(Vec3::ZERO) };
    let stack = [lit, surface];
    assert!(close(evaluate_layers(C, &stack, LayerStage::Surface, &inputs), C * 2.0));
    assert!(close(evaluate_layers(C, &stack, LayerStage::Lit, &inputs), C));
    assert!(close(evaluate_layers(C, &[], LayerStage::Surface, &inputs), C));
}

fn masked(source: MaskSource, invert: bool, strength: f32) -> MaterialLayer {
    // LerpByMask to black: the result is C · (1 − m).
    MaterialLayer {
        mask: LayerMask { source, invert },
        strength,
        ..layer(LayerOp::LerpByMask, Vec4::new(0.0, 0.0, 0.0, 0.25))
    }
}

fn mask_value(l: MaterialLayer, inputs: &LayerInputs) -> f32 {
    let got = eval(&[l], inputs);
    1.0 - got.x / C.x
}

#[test]
fn every_mask_source_by_hand() {
    let mask_tex = TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() };
    let mask_sample = |_: usize| Vec4::new(0.1, 0.2, 0.3, 0.4);
    let inputs = LayerInputs {
        mask_sample: &mask_sample,
        vertex_color: Vec4::new(0.9, 0.6, 0.3, 0.75),
        ao: 0.2,
        ..LayerInputs::at(Vec3::ZERO)
    };
    let m = |source, invert, strength| mask_value(masked(source, invert, strength), &inputs);
    let eq = |a: f32, b: f32| assert!((a - b).abs() < 1e-6, "{a} != {b}");
    eq(m(MaskSource::One, false, 1.0), 1.0);
    eq(m(MaskSource::One, true, 1.0), 0.0);
    eq(m(MaskSource::LayerAlpha, false, 1.0), 0.25);
    eq(m(MaskSource::LayerAlpha, true, 1.0), 0.75);
    for (channel, want) in [(0, 0.1), (1, 0.2), (2, 0.3), (3, 0.4)] {
        eq(m(MaskSource::Texture { texture: mask_tex, channel }, false, 1.0), want);
    }
    eq(m(MaskSource::Texture { texture: mask_tex, channel: 2 }, true, 1.0), 0.7);
    eq(m(MaskSource::VertexColor { channel: 1 }, false, 1.0), 0.6);
    eq(m(MaskSource::VertexColor { channel: 3 }, true, 1.0), 0.25);
    eq(m(MaskSource::Ao, false, 1.0), 0.2);
    eq(m(MaskSource::Ao, true, 1.0), 0.8);
    // Strength multiplies the (inverted) mask, then the product is clamped to [0, 1].
    eq(m(MaskSource::Ao, true, 0.5), 0.4);
    eq(m(MaskSource::Ao, true, 3.0), 1.0);
    eq(m(MaskSource::Ao, false, -1.0), 0.0);
    eq(m(MaskSource::VertexColor { channel: 2 }, false, 2.0), 0.6);
}

#[test]
fn height_band_trapezoid() {
    let band = |axis: Vec3, falloff: f32, p: Vec3| {
        let l = masked(MaskSource::HeightBand { axis, min: 2.0, max: 3.0, falloff }, false, 1.0);
        mask_value(l, &LayerInputs::at(p))
    };
    let y = |h: f32| Vec3::new(7.0, h, -4.0);
    let eq = |a: f32, b: f32| assert!((a - b).abs() < 1e-6, "{a} != {b}");
    // Below, on the lower ramp, inside, on the upper ramp, above.
    for (h, want) in [
        (0.0, 0.0),
        (1.5, 0.0),
        (1.75, 0.5),
        (1.875, 0.75),
        (2.0, 1.0),
        (2.5, 1.0),
        (3.0, 1.0),
        (3.25, 0.5),
        (3.5, 0.0),
        (9.0, 0.0),
    ] {
        eq(band(Vec3::Y, 0.5, y(h)), want);
    }
    // Hard edges: the closed interval [min, max].
    for (h, want) in [(1.999, 0.0), (2.0, 1.0), (2.5, 1.0), (3.0, 1.0), (3.001, 0.0)] {
        eq(band(Vec3::Y, 0.0, y(h)), want);
    }
    // Along another axis: h = axis · p.
    eq(band(Vec3::X, 0.5, Vec3::new(2.5, 100.0, 0.0)), 1.0);
    eq(band(Vec3::NEG_Z, 0.5, Vec3::new(0.0, 2.5, -1.75)), 0.5);
    // Inverted: 1 outside, 0 inside.
    let l = masked(MaskSource::HeightBand { axis: Vec3::Y, min: 2.0, max: 3.0, falloff: 0.5 }, true, 1.0);
    eq(mask_value(l, &LayerInputs::at(y(1.75))), 0.5);
    eq(mask_value(l, &LayerInputs::at(y(2.5))), 0.0);
    eq(height_band(3.1, 2.0, 3.0, 0.4), 0.75);
}

#[test]
fn validation_names_the_problem() {
    let ok = MaterialLayer::default();
    assert_eq!(validate_layers(&[ok; MAX_LAYERS], 0), Ok(()));
    let e = validate_layers(&[ok; MAX_LAYERS + 1], 0).unwrap_err().to_string();
    assert!(e.contains("9 layers") && e.contains('8'), "{e}");
    let tex = TextureRef { texture: 3, tex_coord: 0, transform: UvTransform::default() };
    let cases = [
        (MaterialLayer { texture: Some(tex), ..ok }, "texture 3 is out of range of 2 textures"),
        (
            MaterialLayer {
                mask: LayerMask { source: MaskSource::VertexColor { channel: 4 }, invert: false },
                ..ok
            },
            "channel 4",
        ),
        (MaterialLayer { factor: Vec4::new(1.0, f32::NAN, 1.0, 1.0), ..ok }, "factor"),
        (MaterialLayer { strength: f32::INFINITY, ..ok }, "strength"),
        (
            MaterialLayer {
                mask: LayerMask {
                    source: MaskSource::HeightBand { axis: Vec3::Y, min: 0.0, max: 1.0, falloff: -0.1 },
                    invert: false,
                },
                ..ok
            },
            "falloff -0.1 is negative",
        ),
        (
            MaterialLayer {
                mask: LayerMask {
                    source: MaskSource::HeightBand { axis: Vec3::Y, min: 2.0, max: 1.0, falloff: 0.0 },
                    invert: false,
                },
                ..ok
            },
            "min 2 is above max 1",
        ),
    ];
    for (l, want) in cases {
        let e = validate_layers(&[ok, l], 2).unwrap_err().to_string();
        assert!(e.starts_with("layer 1: ") && e.contains(want), "{e} (want {want})");
    }
}

fn texture(name: &str, seed: u8, srgb: bool) -> Texture {
    let rgba8 = (0..64u32).map(|i| (i as u8).wrapping_mul(seed).wrapping_add(seed)).collect();
    Texture { name: name.into(), width: 4, height: 4, srgb, rgba8 }
}

fn tref(texture: usize, tex_coord: u32, transform: UvTransform) -> TextureRef {
    TextureRef { texture, tex_coord, transform }
}

/// A stack with every op, every mask source, both stages, invert, strength and transforms.
fn stack() -> Vec<MaterialLayer> {
    let t = UvTransform { offset: Vec2::new(0.25, -0.5), rotation: 0.3, scale: Vec2::new(4.0, 2.5) };
    let mask = |source, invert| LayerMask { source, invert };
    let band = MaskSource::HeightBand { axis: Vec3::new(0.0, 0.6, 0.8), min: 1.25, max: 2.5, falloff: 0.3 };
    vec![
        MaterialLayer { op: LayerOp::Modulate, texture: Some(tref(1, 0, t)), ..Default::default() },
        MaterialLayer {
            op: LayerOp::Modulate2x,
            factor: Vec4::new(0.5, 0.25, 0.125, 0.75),
            mask: mask(MaskSource::LayerAlpha, true),
            ..Default::default()
        },
        MaterialLayer {
            op: LayerOp::Add,
            texture: Some(tref(2, 1, UvTransform::default())),
            mask: mask(MaskSource::Texture { texture: tref(3, 0, t), channel: 3 }, false),
            ..Default::default()
        },
        MaterialLayer {
            op: LayerOp::AddSigned,
            mask: mask(MaskSource::VertexColor { channel: 2 }, false),
            strength: 0.375,
            ..Default::default()
        },
        MaterialLayer {
            op: LayerOp::Subtract,
            mask: mask(MaskSource::Ao, true),
            stage: LayerStage::Lit,
            ..Default::default()
        },
        MaterialLayer {
            op: LayerOp::ReplaceByAlpha,
            texture: Some(tref(1, 0, UvTransform::default())),
            mask: mask(band, false),
            strength: 2.0,
            ..Default::default()
        },
        MaterialLayer { op: LayerOp::LerpByMask, mask: mask(MaskSource::One, false), ..Default::default() },
    ]
}

fn layered_scene() -> Scene {
    let quad = Mesh {
        name: "quad".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: vec![Vec3::Z; 4],
        uv0: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        uv1: Some(vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]),
        colors: Some(vec![
            Vec4::new(1.0, 0.5, 0.25, 1.0),
            Vec4::ZERO,
            Vec4::new(0.1, 0.2, 0.3, 0.4),
            Vec4::ONE,
        ]),
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    };
    let material = Material {
        name: "stone".into(),
        base_color_texture: Some(tref(0, 0, UvTransform::default())),
        layers: stack(),
        ..Default::default()
    };
    Scene {
        name: "layers".into(),
        meshes: vec![quad],
        materials: vec![material, Material { name: "plain".into(), ..Default::default() }],
        textures: vec![
            texture("base", 3, true),
            texture("ice", 5, true),
            texture("rust", 7, true),
            texture("mask", 11, false),
        ],
        ..Default::default()
    }
}

/// A layer with texture indices replaced by the textures' names and colour spaces.
fn resolved(s: &Scene, l: &MaterialLayer) -> String {
    let name = |t: &TextureRef| format!("{}/{}", s.textures[t.texture].name, s.textures[t.texture].srgb);
    let mut l = *l;
    let mut names = Vec::new();
    if let Some(t) = &mut l.texture {
        names.push(name(t));
        t.texture = 0;
    }
    if let MaskSource::Texture { texture, .. } = &mut l.mask.source {
        names.push(name(texture));
        texture.texture = 0;
    }
    format!("{l:?} {names:?}")
}

#[test]
fn gltf_round_trip_keeps_the_stack() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("layers.glb");
    let s = layered_scene();
    write_glb(&s, &path).unwrap();
    let json = common_json(&path);
    let used: Vec<&str> =
        json["extensionsUsed"].as_array().unwrap().iter().filter_map(|v| v.as_str()).collect();
    assert!(used.contains(&"LUMEL_material_layers"), "{used:?}");
    assert!(json.get("extensionsRequired").is_none());
    assert_eq!(json["materials"][0]["extensions"]["LUMEL_material_layers"]["layers"][2]["op"], "add");

    let back = lumel_io::load(path.to_str().unwrap()).unwrap();
    assert_eq!(back.materials[0].layers.len(), s.materials[0].layers.len());
    for (a, b) in s.materials[0].layers.iter().zip(&back.materials[0].layers) {
        assert_eq!(resolved(&s, a), resolved(&back, b));
    }
    assert!(back.materials[1].layers.is_empty());
    for (i, t) in back.textures.iter().enumerate() {
        let orig = s.textures.iter().find(|o| o.name == t.name).unwrap();
        assert!(orig.rgba8 == t.rgba8 && orig.srgb == t.srgb, "texture {i} {}", t.name);
    }
    assert_eq!(back.meshes[0].colors, s.meshes[0].colors);
}

fn common_json(path: &std::path::Path) -> serde_json::Value {
    let b = std::fs::read(path).unwrap();
    let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&b[20..20 + len]).unwrap()
}

/// Rewrites the .glb's JSON chunk with `edit`.
fn edit_glb(path: &std::path::Path, edit: impl Fn(&mut serde_json::Value)) {
    let b = std::fs::read(path).unwrap();
    let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let mut json = common_json(path);
    edit(&mut json);
    let bin = &b[20 + len + 8..];
    std::fs::write(path, common::glb_bytes(&json, bin)).unwrap();
}

#[test]
fn bad_extension_names_file_material_and_problem() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 6] = [
        (|j| j["op"] = "blend".into(), "layer 0: unknown op \"blend\""),
        (|j| j["texture"]["index"] = 42.into(), "layer 0: texture: index 42 is out of range of 4 textures"),
        (
            |j| {
                j["mask"] =
                    serde_json::json!({ "source": "texture", "texture": { "index": 1 }, "channel": 7 })
            },
            "channel 7",
        ),
        (|j| j["mask"] = serde_json::json!({ "source": "fog" }), "unknown mask source \"fog\""),
        (|j| j["factor"] = serde_json::json!([1, 2]), "\"factor\""),
        (|j| j["stage"] = "late".into(), "unknown stage \"late\""),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (edit, want)) in cases.into_iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.glb"));
        write_glb(&layered_scene(), &path).unwrap();
        edit_glb(&path, |j| edit(&mut j["materials"][0]["extensions"]["LUMEL_material_layers"]["layers"][0]));
        let e = common::err_text(lumel_io::load(path.to_str().unwrap()), &format!("bad{i}.glb"));
        assert!(e.contains("material 0 \"stone\" LUMEL_material_layers") && e.contains(want), "{e}");
    }
    let path = dir.path().join("many.glb");
    write_glb(&layered_scene(), &path).unwrap();
    edit_glb(&path, |j| {
        let layers = &mut j["materials"][0]["extensions"]["LUMEL_material_layers"]["layers"];
        let first = layers[0].clone();
        layers.as_array_mut().unwrap().extend(std::iter::repeat_n(first, 2));
    });
    let e = common::err_text(lumel_io::load(path.to_str().unwrap()), "many.glb");
    assert!(e.contains("\"stone\"") && e.contains("9 layers, more than the 8 allowed"), "{e}");
}
