//! Number flags out of range through the `lumel` binary: refused before anything is loaded,
//! exit ≠ 0, the message naming the flag, the value and the range, and no output written.

use std::process::Command;

#[test]
fn number_flags_out_of_range_are_refused_naming_the_flag_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let o = out.to_str().unwrap();
    for (flag, value, range) in [
        ("--texel-size", "0", "in [1e-5, 1000] metres"),
        ("--texels-per-metre", "inf", "in [0.001, 100000] texels per metre"),
        ("--sky-intensity", "-1", "a finite number ≥ 0"),
        ("--probe-spacing", "nan", "a finite number > 0"),
        ("--ao-distance", "-2", "a finite number > 0"),
        ("--ao-distance", "1e39", "a finite number > 0"),
        ("--max-page-size", "3", "an integer in [16, 16384]"),
        ("--samples", "0", "an integer in [1, 65536]"),
        ("--indirect-samples", "-4", "an integer in [1, 65536]"),
        ("--tile-size", "0", "an integer in [1, 16384]"),
        ("--threads", "0", "an integer ≥ 1"),
    ] {
        let given = format!("{flag}={value}");
        let args = ["bake", "builtin:cornell", "-o", o, "-q", &given];
        let run = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{flag} {value} should be refused");
        assert!(
            err.contains(flag) && err.contains(&format!("{value} is not {range}")),
            "{flag} {value}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "{flag} {value} left output");
    }
    let png = dir.path().join("x.png");
    for (flag, value) in [("--fov", "0"), ("--exposure", "-1"), ("--time", "inf"), ("--ao-strength", "nan")] {
        let given = format!("{flag}={value}");
        let p = png.to_str().unwrap();
        let args =
            ["render", "builtin:cornell", "-o", p, &given, "--look-from", "0,1,3", "--look-at", "0,1,0"];
        let run = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            !run.status.success() && err.contains(flag) && err.contains(" is not "),
            "{flag} {value}: {err}"
        );
        assert!(!png.exists(), "{flag} {value} left output");
    }
}

#[test]
fn a_sky_colour_that_is_not_finite_names_the_flag_and_component() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let args = ["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "-q", "--sky", "1,inf,0"];
    let run = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{err}");
    assert!(
        err.contains("--sky") && err.contains("sky colour component 1, inf, is not a finite number ≥ 0"),
        "{err}"
    );
    assert!(!out.exists());
}
