//! `lumel bake --lightmap-encoding` writes each encoding's files and reads them back as the
//! same scene; `lumel bench encodings` reports every encoding; a wrong name is refused.

mod common;

use common::names;
use std::process::{Command, Output};

fn lumel(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap()
}

const QUICK: [&str; 9] =
    ["--texel-size", "0.05", "--samples", "1", "--indirect-samples", "1", "--bounces", "1", "-q"];

#[test]
fn each_encoding_writes_its_files_and_info_reads_them_back() {
    for (encoding, ext) in [
        ("ktx2", Some("ktx2")),
        ("exr", Some("exr")),
        ("exr-half", Some("exr")),
        ("rgbm", None),
        ("png", None),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("c.glb");
        let o = lumel(
            &[
                &["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "--lightmap-encoding", encoding],
                &QUICK[..],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{encoding}: {}", String::from_utf8_lossy(&o.stderr));
        let files = names(dir.path());
        let pages = files.iter().filter(|f| f.starts_with("c.lightmap")).count();
        match ext {
            Some(ext) => {
                assert!(pages > 0, "{encoding}: {files:?}");
                assert!(
                    files.iter().filter(|f| f.starts_with("c.lightmap")).all(|f| f.ends_with(ext)),
                    "{files:?}"
                );
            }
            // Pages inside the .glb: beside it only the probes' Bevy irradiance volume.
            None => {
                assert_eq!(files.len(), 2, "{encoding}: {files:?}");
                assert!(
                    files[0] == "c.glb" && files[1].starts_with("c.irradiance0."),
                    "{encoding}: {files:?}"
                );
            }
        }
        let info = lumel(&["info", out.to_str().unwrap(), "--json"]);
        assert!(info.status.success(), "{encoding}: {}", String::from_utf8_lossy(&info.stderr));
        let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
        assert!(v["pages"].as_u64().unwrap() > 0, "{encoding}: {v}");
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.glb");
    let o = lumel(&["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "--lightmap-encoding", "bc7"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("bc7") && err.contains("ktx2, rgbm"), "{err}");
}

#[test]
fn bench_encodings_reports_every_encoding() {
    // Denoised default sampling at 2 cm texels: BC6H's figure depends on how smooth the page is
    // (BENCHMARKS.md), a 1-sample bake's per-texel noise costs it 20 dB.
    let o = lumel(&[
        "bench",
        "encodings",
        "builtin:cornell",
        "--no-views",
        "--json",
        "--texel-size",
        "0.02",
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["encodings"].as_array().unwrap();
    assert_eq!(rows.len(), 7);
    let row = |name: &str| rows.iter().find(|r| r["encoding"].as_str().unwrap().contains(name)).unwrap();
    let (exr, ktx2) = (row("(exr)"), row("(ktx2)"));
    assert!(ktx2["bytes"].as_u64() < exr["bytes"].as_u64(), "{v}");
    // Exact encodings serialise an infinite PSNR as null; the lossy ones have a figure.
    assert!(exr["psnr"]["mpsnr"].is_null(), "{exr}");
    let m = ktx2["psnr"]["mpsnr"].as_f64().unwrap();
    assert!(m > 42.0 && m < 90.0, "BC6H mPSNR {m}");
    assert_eq!(ktx2["gpu_bytes_per_texel"], 1.0);
}
