//! `lumel bench atlas`: its report, and exports that give back the same layout.

use std::process::Command;

fn bench(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .args(["bench", "atlas", "--json", "--runs", "1"])
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn reports_the_layout_and_its_exported_triangles_lay_out_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let a = bench(&["--export-obj", d, "--export-uv", d, "builtin:cornell"]);
    assert_eq!(a["name"], "cornell");
    assert_eq!(a["triangles"], 38);
    let (covered, texels) = (a["covered_texels"].as_u64().unwrap(), a["page_texels"].as_u64().unwrap());
    assert!(covered > 0 && covered <= texels);
    assert!((a["utilisation"].as_f64().unwrap() - covered as f64 / texels as f64).abs() < 1e-12);
    assert_eq!(a["threads"], 1);
    let pages = a["pages"].as_u64().unwrap();
    let uv = std::fs::metadata(dir.path().join("cornell.lumel-uv.bin")).unwrap().len();
    assert_eq!(uv, 4 + 12 * pages + 28 * 38);
    // The OBJ holds exactly the triangles laid out: read back, same texel size, same layout.
    let obj = dir.path().join("cornell.obj");
    let ts = a["texel_size"].as_f64().unwrap().to_string();
    let b = bench(&["--texel-size", &ts, obj.to_str().unwrap()]);
    for k in ["triangles", "charts", "pages", "page_sizes", "covered_texels"] {
        assert_eq!(a[k], b[k], "{k}");
    }
}

#[test]
fn a_missing_mesh_fails_before_any_layout_runs() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lumel"))
        .args(["bench", "atlas", "builtin:cloister", "--mesh", "no/such.obj", "--json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("no/such.obj"), "{err}");
    assert!(out.stdout.is_empty(), "no result printed: {}", String::from_utf8_lossy(&out.stdout));
}
