//! `lumel.toml` manifests: a glTF written by the exporter plus layers, lights and bake
//! settings; every bad manifest names the file and the line of the offending value.

use glam::{Vec2, Vec3, Vec4};
use lumel_io::gltf::export::write_glb;
use lumel_io::manifest::{read_manifest, AtlasLayout, BakeOverrides};
use lumel_io::{codec::hdr, load, manifest};
use lumel_scene::*;
use std::path::{Path, PathBuf};

/// `room.glb` (a quad in "Stone", another in "Metal") and `ice.png` in `dir`.
fn fixture(dir: &Path) {
    let quad = |material: usize, y: f32| Mesh {
        name: format!("quad{material}"),
        material,
        positions: vec![
            Vec3::new(0.0, y, 0.0),
            Vec3::new(1.0, y, 0.0),
            Vec3::new(1.0, y, 1.0),
            Vec3::new(0.0, y, 1.0),
        ],
        normals: vec![Vec3::Y; 4],
        uv0: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![0, 2, 1, 0, 3, 2],
        ..Default::default()
    };
    let scene = Scene {
        name: "room".into(),
        meshes: vec![quad(0, 0.0), quad(1, 1.0)],
        materials: vec![
            Material {
                name: "Stone".into(),
                base_color: Vec4::new(0.5, 0.5, 0.5, 1.0),
                ..Default::default()
            },
            Material { name: "Metal".into(), ..Default::default() },
        ],
        ..Default::default()
    };
    write_glb(&scene, &dir.join("room.glb")).unwrap();
    let ice: Vec<u8> = (0..16u8).flat_map(|i| [200, 220, 240, i * 16]).collect();
    image::save_buffer(dir.join("ice.png"), &ice, 4, 4, image::ColorType::Rgba8).unwrap();
}

const GOOD: &str = r#"scene = "room.glb"

[bake]
texel_size = 0.05
bounces = 3
ao_distance = 0.5
denoise = false
denoiser = "oidn"
atlas = "grid"

[[lights]]
type = "point"
name = "lamp"
position = [0, 2, 0]
color = [1, 0.5, 0.25]
intensity = 120
radius = 0.1

[[lights]]
type = "rect"
position = [0, 3, 0]
direction = [0, -2, 0]
width = 0.5
height = 0.25
intensity = 500

[[materials]]
name = "Stone"

[[materials.layers]]
op = "replace-by-alpha"
texture = "ice.png"
uv_scale = [4.0, 4.0]
uv_offset = [0.5, 0.25]
factor = [1, 1, 1, 1]
mask = { source = "height-band", axis = [0, 1, 0], min = 2.0, max = 3.0, falloff = 0.3 }
strength = 0.5

[[materials.layers]]
op = "modulate"
factor = [0.3, 0.25, 0.2]
mask = { source = "ao", invert = true }

[[materials.layers]]
op = "lerp-by-mask"
texture = "builtin:rust"
tex_coord = 1
mask = { source = "texture", texture = "ice.png", channel = 3 }
stage = "lit"

[[materials.layers]]
op = "add"
mask = "layer-alpha"

[[materials.layers]]
op = "modulate-2x"
mask = { source = "vertex-color", channel = 0 }
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn manifest_adds_layers_lights_and_bake_settings() {
    let dir = tempfile::tempdir().unwrap();
    fixture(dir.path());
    let path = write(dir.path(), "lumel.toml", GOOD);
    let m = read_manifest(&path).unwrap();
    assert_eq!(Path::new(&m.scene), dir.path().join("room.glb"));
    let want = BakeOverrides {
        texel_size: Some(0.05),
        bounces: Some(3),
        ao_distance: Some(0.5),
        denoise: Some(false),
        denoiser: Some("oidn".into()),
        atlas: Some(AtlasLayout::Grid),
        ..Default::default()
    };
    assert_eq!(m.bake, want);
    // ice.png as colour and as a mask, and the built-in rust.
    assert_eq!(m.textures.len(), 3);
    assert_eq!(m.materials.len(), 1);
    assert_eq!((m.materials[0].line, m.materials[0].column), (28, 8));

    let s = lumel_io::load(path.to_str().unwrap()).unwrap();
    assert_eq!(s.lights.len(), 2);
    let lamp = &s.lights[0];
    assert_eq!(
        (lamp.name.as_str(), lamp.kind, lamp.intensity, lamp.radius),
        ("lamp", LightKind::Point, 120.0, 0.1)
    );
    assert_eq!((lamp.position, lamp.color), (Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.0, 0.5, 0.25)));
    let LightKind::Rect { width, height, right } = s.lights[1].kind else { panic!("{:?}", s.lights[1].kind) };
    assert_eq!((width, height, s.lights[1].direction), (0.5, 0.25, Vec3::NEG_Y));
    assert!(right.dot(Vec3::Y).abs() < 1e-6 && (right.length() - 1.0).abs() < 1e-6);

    let stone = &s.materials[0];
    assert!(s.materials[1].layers.is_empty());
    assert_eq!(stone.layers.len(), 5);
    let tex = |t: &TextureRef| (s.textures[t.texture].name.as_str(), s.textures[t.texture].srgb);
    let l = &stone.layers;
    assert_eq!(l[0].op, LayerOp::ReplaceByAlpha);
    let t0 = l[0].texture.unwrap();
    assert_eq!(tex(&t0), ("ice", true));
    assert_eq!(
        (t0.tex_coord, t0.transform.scale, t0.transform.offset),
        (0, Vec2::splat(4.0), Vec2::new(0.5, 0.25))
    );
    let band = MaskSource::HeightBand { axis: Vec3::Y, min: 2.0, max: 3.0, falloff: 0.3 };
    assert_eq!(
        (l[0].mask, l[0].strength, l[0].stage),
        (LayerMask { source: band, invert: false }, 0.5, LayerStage::Surface)
    );
    assert_eq!(
        (l[1].op, l[1].factor, l[1].texture),
        (LayerOp::Modulate, Vec4::new(0.3, 0.25, 0.2, 1.0), None)
    );
    assert_eq!(l[1].mask, LayerMask { source: MaskSource::Ao, invert: true });
    assert_eq!(
        (l[2].op, l[2].stage, l[2].texture.unwrap().tex_coord),
        (LayerOp::LerpByMask, LayerStage::Lit, 1)
    );
    assert_eq!(tex(&l[2].texture.unwrap()), ("rust", true));
    let MaskSource::Texture { texture, channel: 3 } = l[2].mask.source else { panic!("{:?}", l[2].mask) };
    assert_eq!(tex(&texture), ("ice", false));
    assert_eq!((l[3].op, l[3].mask.source), (LayerOp::Add, MaskSource::LayerAlpha));
    assert_eq!((l[4].op, l[4].mask.source), (LayerOp::Modulate2x, MaskSource::VertexColor { channel: 0 }));
    assert_eq!(stone.validate_layers(s.textures.len()), Ok(()));
    // The ice mask reads the PNG's alpha as it is.
    let mask = &s.textures[texture.texture];
    assert_eq!(mask.rgba8[4 * 5 + 3], 80);
}

/// The manifest's error for `text` (written as `name`), which must name it and `line`.
fn error_at(dir: &Path, name: &str, text: &str, line: usize) -> String {
    let path = write(dir, name, text);
    let e = match lumel_io::load(path.to_str().unwrap()) {
        Ok(_) => panic!("{name} should fail"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains(name), "does not name {name}: {e}");
    assert!(e.contains(&format!("line {line}, column ")), "{name}: wanted line {line}: {e}");
    e
}

fn layer_manifest(layer: &str) -> String {
    format!("scene = \"room.glb\"\n\n[[materials]]\nname = \"Stone\"\n\n[[materials.layers]]\n{layer}\n")
}

#[test]
fn bad_manifests_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fixture(d);
    // Layer keys start on line 7.
    let e = error_at(d, "op.toml", &layer_manifest("strength = 1.0\nop = \"blend\""), 8);
    assert!(e.contains("unknown operation \"blend\"") && e.contains("replace-by-alpha"), "{e}");
    let e = error_at(d, "missing.toml", &layer_manifest("op = \"modulate\"\n\ntexture = \"nope.png\""), 9);
    assert!(e.contains("texture \"nope.png\"") && e.contains("line 9, column 11"), "{e}");
    let e = error_at(d, "key.toml", &layer_manifest("op = \"add\"\nstrenght = 2.0"), 8);
    assert!(e.contains("unknown field `strenght`"), "{e}");
    let e = error_at(d, "type.toml", &layer_manifest("op = \"add\"\nstrength = \"high\""), 8);
    assert!(e.contains("invalid type"), "{e}");
    let e = error_at(d, "source.toml", &layer_manifest("op = \"add\"\n\n\nmask = { source = \"fog\" }"), 10);
    assert!(e.contains("unknown mask source \"fog\""), "{e}");
    let e = error_at(
        d,
        "channel.toml",
        &layer_manifest("op = \"add\"\nmask = { source = \"vertex-color\", channel = 5 }"),
        8,
    );
    assert!(e.contains("channel 5"), "{e}");
    let e = error_at(
        d,
        "mask_key.toml",
        &layer_manifest("op = \"add\"\nmask = { source = \"ao\", inverted = true }"),
        8,
    );
    assert!(e.contains("unknown field `inverted`"), "{e}");
    let e = error_at(d, "builtin.toml", &layer_manifest("op = \"add\"\ntexture = \"builtin:lava\""), 8);
    assert!(e.contains("unknown built-in texture \"lava\"") && e.contains("ice"), "{e}");
    let e = error_at(
        d,
        "band.toml",
        &layer_manifest("op = \"add\"\nmask = { source = \"height-band\", min = 3, max = 2 }"),
        8,
    );
    assert!(e.contains("min ≤ max"), "{e}");

    // Nine layers: the error points at the ninth one's table (line 30).
    let nine: String = (0..9).map(|_| "[[materials.layers]]\nop = \"add\"\n\n").collect();
    let text = format!("scene = \"room.glb\"\n\n[[materials]]\nname = \"Stone\"\n\n{nine}");
    let e = error_at(d, "nine.toml", &text, 30);
    assert!(e.contains("9 layers, more than the 8 allowed"), "{e}");

    let text = "scene = \"room.glb\"\n\n[[materials]]\nname = \"Stone\"\n\n[[materials]]\nname = \"Ston\"\n";
    let e = error_at(d, "name.toml", text, 7);
    assert!(e.contains("no material named \"Ston\"") && e.contains("\"Stone\", \"Metal\""), "{e}");

    let e = error_at(d, "top.toml", "scene = \"room.glb\"\nlayers = []\n", 2);
    assert!(e.contains("unknown field `layers`"), "{e}");
    let e = error_at(d, "scene.toml", "\nscene = \"gone.glb\"\n", 2);
    assert!(e.contains("gone.glb"), "{e}");
    let e =
        error_at(d, "light.toml", "scene = \"room.glb\"\n[[lights]]\ntype = \"laser\"\nintensity = 1\n", 3);
    assert!(e.contains("unknown light type \"laser\""), "{e}");
    let e = error_at(d, "bake.toml", "scene = \"room.glb\"\n[bake]\natlas = \"charts\"\nsamples = 0\n", 4);
    assert!(e.contains("bake.samples 0 is not in [1, 65536]"), "{e}");
    let e = error_at(d, "denoiser.toml", "scene = \"room.glb\"\n[bake]\ndenoiser = \"optix\"\n", 3);
    assert!(e.contains("unknown denoiser \"optix\""), "{e}");
    let both = "scene = \"room.glb\"\n[bake]\ntexel_size = 0.1\ntexels_per_metre = 40\n";
    let e = error_at(d, "density.toml", both, 4);
    assert!(e.contains("both set"), "{e}");
    let e = error_at(d, "tpm.toml", "scene = \"room.glb\"\n[bake]\ntexels_per_metre = -3\n", 3);
    assert!(e.contains("bake.texels_per_metre -3 is not in [0.001, 100000] texels per metre"), "{e}");
    let e = error_at(d, "syntax.toml", "scene = \"room.glb\"\n[bake\n", 2);
    assert!(!e.is_empty());
}

#[test]
fn line_column_counts_characters() {
    let text = "a = 1\nbé = \"x\"\n";
    assert_eq!(manifest::line_column(text, 0), (1, 1));
    assert_eq!(manifest::line_column(text, 6), (2, 1));
    // "bé = " is 6 bytes, 5 characters.
    assert_eq!(manifest::line_column(text, 12), (2, 6));
    assert_eq!(manifest::line_column(text, 999), (3, 1));
}

#[test]
fn a_manifest_sets_the_sky() {
    let dir = tempfile::tempdir().unwrap();
    fixture(dir.path());
    let write = |body: &str| {
        let p = dir.path().join("lumel.toml");
        std::fs::write(&p, format!("scene = \"room.glb\"\n{body}")).unwrap();
        p
    };
    let p = write("sky = [100, 200, 300]\nsky_intensity = 2\n");
    let scene = load(p.to_str().unwrap()).unwrap();
    assert_eq!(scene.sky, Some(Sky::Uniform(Vec3::new(200.0, 400.0, 600.0))));
    let mut map = Lightmap::new(4, 2, LightmapFilter::Nearest);
    map.texels[3] = [5.0, 6.0, 7.0];
    hdr::write_exr(&dir.path().join("dusk.exr"), &map).unwrap();
    let scene = load(write("sky = \"dusk.exr\"\n").to_str().unwrap()).unwrap();
    match scene.sky {
        Some(Sky::Map(m)) => assert_eq!((m.width, m.height, m.texels[3]), (4, 2, [5.0, 6.0, 7.0])),
        other => panic!("{other:?}"),
    }
    let e = load(write("\nsky = \"nowhere.hdr\"\n").to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("lumel.toml") && e.contains("line 3") && e.contains("nowhere.hdr"), "{e}");
    let e = load(write("sky = [1, -2, 3]\n").to_str().unwrap()).unwrap_err().to_string();
    assert!(e.contains("line 2, column 7: sky[1] -2 is not a finite number ≥ 0"), "{e}");
}

#[test]
fn a_manifest_adds_probes_and_reflective_materials() {
    let dir = tempfile::tempdir().unwrap();
    fixture(dir.path());
    let p = dir.path().join("lumel.toml");
    let body = r#"scene = "room.glb"

[[probes]]
name = "courtyard"
position = [0.5, 0.5, 0.5]
size = 64
box_min = [0, 0, 0]
box_max = [1, 2, 1]

[[probes]]
position = [0, 1, 0]
dynamic = true
faces_per_frame = 2
exclude = "quad1"

[[probes]]
position = [0, 2, 0]
dynamic = true
on_change = true

[[materials]]
name = "Metal"
reflectivity = 0.6
roughness = 0.2
"#;
    std::fs::write(&p, body).unwrap();
    let scene = load(p.to_str().unwrap()).unwrap();
    assert_eq!(scene.probes.len(), 3);
    assert!(scene.probes[2].on_change && !scene.probes[1].on_change);
    let (a, b) = (&scene.probes[0], &scene.probes[1]);
    assert_eq!((a.name.as_str(), a.size, a.dynamic), ("courtyard", 64, false));
    assert_eq!(a.box_extent, Some((Vec3::ZERO, Vec3::new(1.0, 2.0, 1.0))));
    assert_eq!((b.dynamic, b.faces_per_frame, b.exclude.as_deref(), b.size), (true, 2, Some("quad1"), 128));
    let metal = scene.materials.iter().find(|m| m.name == "Metal").unwrap();
    assert_eq!((metal.reflectivity, metal.roughness), (0.6, 0.2));
    for (bad, line, what) in [
        // A probe's error points at its table.
        ("[[probes]]\nposition = [0, 0, 0]\nfaces_per_frame = 7\n", 2, "faces_per_frame"),
        ("[[probes]]\nposition = [0, 0, 0]\non_change = true\n", 2, "on_change"),
        ("[[probes]]\nposition = [0, 0, 0]\nbox_min = [1, 1, 1]\nbox_max = [0, 2, 2]\n", 2, "box_min"),
        ("[[materials]]\nname = \"Metal\"\nreflectivity = 1.5\n", 4, "reflectivity"),
    ] {
        std::fs::write(&p, format!("scene = \"room.glb\"\n{bad}")).unwrap();
        let e = load(p.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("lumel.toml") && e.contains(&format!("line {line}")) && e.contains(what), "{e}");
    }
}

#[test]
fn billboard_emitters_scatter_instances_in_their_box() {
    let dir = tempfile::tempdir().unwrap();
    fixture(dir.path());
    let text = r#"scene = "room.glb"

[[billboards]]
name = "smoke"
sheet = "builtin:smoke"
cols = 8
rows = 8
fps = 12
play = "ping-pong"
blend = "alpha"
soft_distance = 0.2
position = [0.5, 2.0, 0.5]
spread = [0.2, 0.5, 0.2]
count = 50
size = [0.6, 0.6]
size_jitter = 0.3
rotation_jitter = 3.0
start_jitter = 4.0

[[billboards]]
sheet = "builtin:tree"
orientation = "cylindrical"
blend = "alpha-test"
cast_shadows = true
position = [0, 0, 0]
"#;
    let path = write(dir.path(), "lumel.toml", text);
    let scene = lumel_io::load(path.to_str().unwrap()).unwrap();
    let (smoke, tree) = (&scene.billboards[0], &scene.billboards[1]);
    assert_eq!((smoke.instances.len(), smoke.frames, smoke.play), (50, 64, PlayMode::PingPong));
    assert_eq!(scene.textures[smoke.sheet].name, "smoke");
    for b in &smoke.instances {
        assert!(
            (b.position - Vec3::new(0.5, 2.0, 0.5)).abs().cmple(Vec3::new(0.2, 0.5, 0.2)).all(),
            "{}",
            b.position
        );
        assert!(b.size.x >= 0.6 * 0.7 - 1e-6 && b.size.x <= 0.6 * 1.3 + 1e-6);
        assert!((0.0..=4.0).contains(&b.start) && b.rotation.abs() <= 3.0);
    }
    // Deterministic: the same manifest gives the same instances.
    let again = lumel_io::load(path.to_str().unwrap()).unwrap();
    assert_eq!(again.billboards, scene.billboards);
    assert_eq!(tree.orientation, Orientation::Cylindrical(Vec3::Y));
    assert!(tree.cast_shadows && matches!(tree.blend, BillboardBlend::AlphaTest(_)));
    let bad = "scene = \"room.glb\"\n\n[[billboards]]\nsheet = \"builtin:smoke\"\nblend = \"glow\"\nposition = [0, 0, 0]\n";
    let e = error_at(dir.path(), "bad.toml", bad, 3);
    assert!(e.contains("blend"), "{e}");
}
