//! `[[presets]]`: a manifest's lightings of one scene. The first is the default; each drops
//! the lights it names, adds its own and may replace the sky; bad presets name the manifest
//! and the line.

use glam::Vec3;
use lumel_io::{load_preset, LoadOptions};
use lumel_scene::{LightKind, Sky};
use std::path::{Path, PathBuf};

const DAY_NIGHT: &str = r#"scene = "builtin:cornell-points"

[[lights]]
type = "point"
name = "reading lamp"
position = [0.2, 0.3, 0.2]
intensity = 5

[[presets]]
name = "day"

[[presets]]
name = "night"
sky = [0.02, 0.03, 0.05]
lights_off = ["light_0_0", "reading lamp"]
emissive = { light = [0, 0, 0], white = [0.5, 0.5, 0.5] }

[[presets.lights]]
type = "spot"
name = "torch"
position = [0.0, 0.5, 0.0]
intensity = 40

[[presets]]
name = "dark"
lights_off = ["*"]
sky = "none"
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn names(s: &lumel_scene::Scene) -> Vec<String> {
    s.lights.iter().map(|l| l.name.clone()).collect()
}

#[test]
fn presets_drop_add_and_replace_lights_and_sky() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "lumel.toml", DAY_NIGHT);
    let spec = path.to_str().unwrap();
    let o = LoadOptions::default();
    let base = lumel_io::load("builtin:cornell-points").unwrap();
    assert_eq!(base.lights.len(), 16);

    // No preset asked: the first ("day"), which changes nothing.
    let default = load_preset(spec, &o, None).unwrap();
    let day = load_preset(spec, &o, Some("day")).unwrap();
    assert_eq!(names(&default), names(&day));
    assert_eq!(day.lights.len(), 17);
    assert_eq!(day.sky, base.sky);

    let night = load_preset(spec, &o, Some("night")).unwrap();
    let n = names(&night);
    assert_eq!(n.len(), 16, "{n:?}");
    assert!(!n.contains(&"light_0_0".to_string()) && !n.contains(&"reading lamp".to_string()));
    assert!(n.contains(&"light_3_3".to_string()));
    let torch = night.lights.iter().find(|l| l.name == "torch").unwrap();
    assert!(matches!(torch.kind, LightKind::Spot { .. }) && torch.intensity == 40.0);
    assert_eq!(torch.position, Vec3::new(0.0, 0.5, 0.0));
    assert_eq!(night.sky, Some(Sky::Uniform(Vec3::new(0.02, 0.03, 0.05))));
    let emissive =
        |s: &lumel_scene::Scene, name: &str| s.materials.iter().find(|m| m.name == name).unwrap().emissive;
    assert_eq!((emissive(&night, "light"), emissive(&night, "white")), (Vec3::ZERO, Vec3::splat(0.5)));
    assert_eq!(emissive(&day, "light"), Vec3::splat(10_000.0));
    // The geometry and materials are the same in every preset.
    assert_eq!(night.meshes.len(), day.meshes.len());
    assert_eq!(night.materials.len(), day.materials.len());

    let dark = load_preset(spec, &o, Some("dark")).unwrap();
    assert!(dark.lights.is_empty() && dark.sky.is_none());

    let names = lumel_io::manifest::read_manifest(&path).unwrap().presets;
    assert_eq!(names.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(), ["day", "night", "dark"]);
}

#[test]
fn an_unknown_preset_or_a_preset_of_a_plain_scene_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "lumel.toml", DAY_NIGHT);
    let o = LoadOptions::default();
    let e = load_preset(path.to_str().unwrap(), &o, Some("dusk")).unwrap_err().to_string();
    assert!(e.contains("lumel.toml") && e.contains("\"dusk\"") && e.contains("\"night\""), "{e}");
    let e = load_preset("builtin:cornell", &o, Some("night")).unwrap_err().to_string();
    assert!(e.contains("builtin:cornell") && e.contains("manifest"), "{e}");
    let plain = write(dir.path(), "plain.toml", "scene = \"builtin:cornell\"\n");
    let e = load_preset(plain.to_str().unwrap(), &o, Some("night")).unwrap_err().to_string();
    assert!(e.contains("defines no presets"), "{e}");
    assert!(load_preset(plain.to_str().unwrap(), &o, None).is_ok());
}

#[test]
fn bad_presets_name_the_manifest_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = LoadOptions::default();
    let cases = [
        ("[[presets]]\nname = \"a\"\n\n[[presets]]\nname = \"a\"\n", 5, "a second preset"),
        ("[[presets]]\nname = \"  \"\n", 2, "needs a name"),
        ("[[presets]]\nname = \"a\"\nsky = \"purple\"\n", 3, "sky"),
        ("[[presets]]\nname = \"a\"\nlights_off = [\"nobody\"]\n", 2, "no light named \"nobody\""),
        (
            "[[presets]]\nname = \"a\"\n[[presets.lights]]\ntype = \"point\"\nintensity = -1\n",
            5,
            "presets[0].lights[0].intensity -1 is not a finite number ≥ 0",
        ),
        ("[[presets]]\nname = \"a\"\nbrightness = 2\n", 3, "brightness"),
        (
            "[[presets]]\nname = \"a\"\nemissive = { glass = [1, 1, -1] }\n",
            3,
            "presets[0].emissive.\"glass\"[2] -1 is not a finite number ≥ 0",
        ),
        ("[[presets]]\nname = \"a\"\nemissive = { glass = [1, 1, 1] }\n", 2, "no material named \"glass\""),
    ];
    for (i, (body, line, what)) in cases.iter().enumerate() {
        let name = format!("bad{i}.toml");
        let path = write(dir.path(), &name, &format!("scene = \"builtin:cornell\"\n{body}"));
        let e = match load_preset(path.to_str().unwrap(), &o, None) {
            Ok(_) => panic!("{name} should fail"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(&name) && e.contains(what), "{name}: {e}");
        assert!(e.contains(&format!("line {}, column ", line + 1)), "{name}: wanted line {}: {e}", line + 1);
    }
}
