//! Manifest numbers out of their ranges are errors naming the manifest, the line and column,
//! the table entry and key, the value and the range: TOML's `nan` and `inf`, numbers beyond
//! f32 (`1e39`), negative intensities, colours outside [0, 1], cones out of order.

use lumel_io::manifest::read_manifest;

/// The error of the manifest `body` (after a `scene` line), which must name the file.
fn error(body: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("values.toml");
    std::fs::write(&path, format!("scene = \"builtin:cornell\"\n{body}")).unwrap();
    match read_manifest(&path) {
        Ok(_) => panic!("should fail:\n{body}"),
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains("values.toml: line "), "does not name the file and line: {e}");
            e
        }
    }
}

#[test]
fn manifest_numbers_out_of_range_name_the_key_and_range() {
    let light = "[[lights]]\ntype = \"spot\"\nintensity = 10\n";
    let billboard = "[[billboards]]\nsheet = \"builtin:smoke\"\nposition = [0, 1, 0]\n";
    for (body, want) in [
        ("sky_intensity = -1\n", "line 2, column 17: sky_intensity -1 is not a finite number ≥ 0"),
        ("sky_intensity = nan\n", "sky_intensity NaN is not a finite number ≥ 0"),
        ("sky = [1, 1e39, 0]\n", "line 2, column 7: sky[1] inf is not a finite number ≥ 0"),
        ("[bake]\ntexel_size = 0\n", "line 3, column 14: bake.texel_size 0 is not in [1e-5, 1000] metres per texel"),
        ("[bake]\ntexel_size = inf\n", "bake.texel_size inf is not in [1e-5, 1000]"),
        ("[bake]\nao_distance = -2\n", "bake.ao_distance -2 is not a finite number > 0"),
        ("[bake]\nmax_page_size = 3\n", "line 3, column 17: bake.max_page_size 3 is not in [16, 16384]"),
        ("[bake]\nindirect_samples = 100000\n", "bake.indirect_samples 100000 is not in [1, 65536]"),
        ("[[lights]]\ntype = \"point\"\nintensity = 1e39\n", "line 4, column 13: lights[0].intensity inf is not a finite number ≥ 0"),
        (&format!("{light}color = [1, 2, 0]\n"), "line 2, column 1: lights[0].color[1] 2 is not in [0, 1]"),
        (&format!("{light}position = [0, nan, 0]\n"), "lights[0].position[1] NaN is not a finite number"),
        (&format!("{light}direction = [0, -inf, 0]\n"), "line 5, column 13: lights[0].direction[1] -inf is not a finite number"),
        (&format!("{light}range = 0\n"), "lights[0].range 0 is not a finite number > 0"),
        (&format!("{light}radius = -0.1\n"), "lights[0].radius -0.1 is not a finite number ≥ 0"),
        (&format!("{light}outer_cone_deg = 120\n"), "lights[0].outer_cone_deg 120 is not in [0, 90] degrees"),
        (
            &format!("{light}inner_cone_deg = 50\nouter_cone_deg = 40\n"),
            "lights[0]: inner_cone_deg 50 is not below outer_cone_deg 40",
        ),
        ("[[lights]]\ntype = \"rect\"\nintensity = 1\nwidth = inf\nheight = 1\n", "lights[0].width inf is not a finite number > 0"),
        ("[[materials]]\nname = \"a\"\nreflectivity = 1.5\n", "line 4, column 16: materials[0].reflectivity 1.5 is not in [0, 1]"),
        ("[[materials]]\nname = \"a\"\nnormal_scroll = [[0, 0], [nan, 0]]\n", "materials[0].normal_scroll[1][0] NaN is not a finite number"),
        (
            "[[materials]]\nname = \"a\"\n[[materials.layers]]\nop = \"add\"\nstrength = inf\n",
            "line 6, column 12: materials[0].layers[0].strength inf is not a finite number",
        ),
        (
            "[[materials]]\nname = \"a\"\n[[materials.layers]]\nop = \"add\"\nfactor = [1, 1e39, 1]\n",
            "materials[0].layers[0].factor[1] inf is not a finite number",
        ),
        (
            "[[materials]]\nname = \"a\"\n[[materials.layers]]\nop = \"add\"\ntexture = \"builtin:rust\"\nuv_scale = [1, inf]\n",
            "materials[0].layers[0].uv_scale[1] inf is not a finite number",
        ),
        (
            "[[materials]]\nname = \"a\"\n[[materials.layers]]\nop = \"add\"\nmask = { source = \"height-band\", min = 0, max = 1, falloff = -1 }\n",
            "materials[0].layers[0].mask.falloff -1 is not a finite number ≥ 0",
        ),
        ("[[probes]]\nposition = [0, inf, 0]\n", "probes[0].position[1] inf is not a finite number"),
        ("[[motions]]\nmesh = \"m\"\npivot = [0, 0, 0]\naxis = [0, 1, 0]\nperiod = inf\n", "motions[0].period inf is not a finite number"),
        ("[[motions]]\nmesh = \"m\"\npivot = [nan, 0, 0]\naxis = [0, 1, 0]\nperiod = 2\n", "motions[0].pivot[0] NaN is not a finite number"),
        (&format!("{billboard}fps = -12\n"), "billboards[0].fps -12 is not a finite number ≥ 0"),
        (&format!("{billboard}tint = [1, 1, -1, 1]\n"), "billboards[0].tint[2] -1 is not a finite number ≥ 0"),
        (&format!("{billboard}size = [0, 1]\n"), "billboards[0].size[0] 0 is not a finite number > 0"),
        (&format!("{billboard}spread = [1, 1, inf]\n"), "billboards[0].spread[2] inf is not a finite number ≥ 0"),
        (&format!("{billboard}size_jitter = 1\n"), "billboards[0].size_jitter 1 is not in [0, 1)"),
        (&format!("{billboard}blend = \"alpha-test\"\ncutoff = 2\n"), "billboards[0].cutoff 2 is not in [0, 1]"),
        (&format!("{billboard}intensity = nan\n"), "billboards[0].intensity NaN is not a finite number ≥ 0"),
        ("[[probe_volume]]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nspacing = -1\n", "probe_volume[0].spacing -1 is not a finite number > 0"),
        ("[[presets]]\nname = \"night\"\nsky_intensity = inf\n", "line 4, column 17: presets[0].sky_intensity inf is not a finite number ≥ 0"),
        ("[[presets]]\nname = \"night\"\nemissive = { lamp = [1, nan, 1] }\n", "presets[0].emissive.\"lamp\"[1] NaN is not a finite number ≥ 0"),
    ] {
        let e = error(body);
        assert!(e.contains(want), "expected \"{want}\" in: {e}");
    }
}

#[test]
fn manifest_numbers_in_range_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ok.toml");
    let text = "scene = \"builtin:cornell\"\nsky = [0, 0.5, 2]\nsky_intensity = 0\n\
        [bake]\ntexel_size = 1e-5\nmax_page_size = 16\n\
        [[lights]]\ntype = \"spot\"\nintensity = 0\ncolor = [0, 1, 0.5]\ninner_cone_deg = 0\nouter_cone_deg = 90\n";
    std::fs::write(&path, text).unwrap();
    let m = read_manifest(&path).unwrap();
    assert_eq!((m.bake.texel_size, m.bake.max_page_size, m.lights.len()), (Some(1e-5), Some(16), 1));
}
