//! A .glb and its sidecars (KTX2 pages, EXR direction pages and sky) are written as one set: an export stopped dead at any stage
//! (a panic inside it stands for a kill: nothing after it runs, no clean-up) leaves the
//! previous set or the new one, whole; the next export sweeps what the stopped one left.

mod common;

use common::names;
use glam::{Vec2, Vec3};
use lumel_io::fs::output_set::Stage;
use lumel_io::gltf::export::{write_glb, write_glb_observed, ExportOptions};
use lumel_io::gltf::import as gltf_import;
use lumel_scene::*;
use std::path::Path;

/// A triangle lit by a 2×2 page of value `e` with a directional page, under a map sky.
fn scene(e: f32) -> Scene {
    let mesh = Mesh {
        name: "tri".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
        normals: vec![Vec3::Y; 3],
        uv0: vec![Vec2::ZERO; 3],
        uv1: Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y]),
        indices: vec![0, 2, 1],
        ..Default::default()
    };
    let mut page = Lightmap::new(2, 2, LightmapFilter::Bilinear);
    page.texels = vec![[e, e * 0.5, 1.0]; 4];
    page.direction = Some(vec![[0.0, 1.0, 0.0, 1.0]; 4]);
    let material = Material { lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }), ..Default::default() };
    let sky = EnvironmentMap { width: 2, height: 1, texels: vec![[e; 3]; 2], intensity: 1.0 };
    Scene {
        name: "s".into(),
        meshes: vec![mesh],
        materials: vec![material],
        lightmaps: vec![page],
        sky: Some(Sky::Map(sky)),
        ..Default::default()
    }
}

/// The value of the first texel of the .glb's page as it loads, to 0.1 (the default page is
/// BC6H, within 1% on a flat page; every test value is a whole number).
fn texel(path: &Path) -> f32 {
    (gltf_import::load(path).unwrap().lightmaps[0].texels[0][0] * 10.0).round() / 10.0
}

/// Runs an export of `scene(e)` that stops dead at `stage`.
fn stopped_at(path: &Path, e: f32, stage: Stage) {
    let r = std::panic::catch_unwind(|| {
        let _ = write_glb_observed(&scene(e), path, &ExportOptions::default(), &mut |s| {
            if s == stage {
                panic!("stopped at {s:?}");
            }
        });
    });
    assert!(r.is_err(), "the export reached {stage:?}");
}

#[test]
fn sidecars_are_named_by_content_and_the_previous_set_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.glb");
    let first = write_glb(&scene(2.0), &path).unwrap();
    assert_eq!(first.files.len(), 4, "the .glb, the page, its direction page, the sky: {:?}", first.files);
    let again = write_glb(&scene(2.0), &path).unwrap();
    assert_eq!(first.files, again.files, "the same content gives the same names");
    let second = write_glb(&scene(3.0), &path).unwrap();
    assert_eq!(texel(&path), 3.0);
    let want: Vec<String> =
        second.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    let mut sorted = want.clone();
    sorted.sort();
    assert_eq!(names(dir.path()), sorted, "only the new set is left");
    // The direction page did not change, so it keeps its name; the others are new.
    assert_eq!(first.files[2], second.files[2]);
    assert_ne!(first.files[1], second.files[1]);
}

#[test]
fn an_export_stopped_before_the_commit_leaves_the_previous_set() {
    for stage in [Stage::Written, Stage::Renamed] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.glb");
        let old = write_glb(&scene(2.0), &path).unwrap();
        stopped_at(&path, 5.0, stage);
        assert_eq!(texel(&path), 2.0, "{stage:?}: the previous .glb loads, with its own pages");
        for f in &old.files {
            assert!(f.is_file(), "{stage:?}: {} is gone", f.display());
        }
        let visible: Vec<String> = names(dir.path()).into_iter().filter(|n| !n.starts_with('.')).collect();
        let hidden = names(dir.path()).len() - visible.len();
        match stage {
            // Everything new is still under hidden temporary names.
            Stage::Written => assert_eq!((visible.len(), hidden), (4, 4), "{:?}", names(dir.path())),
            // The new page and sky are in place, unreferenced (the direction page did not
            // change: same name, same bytes); the new .glb is still hidden.
            _ => assert_eq!((visible.len(), hidden), (6, 1), "{:?}", names(dir.path())),
        }
        // The next export sweeps the leftovers and the previous set.
        let new = write_glb(&scene(7.0), &path).unwrap();
        assert_eq!(texel(&path), 7.0);
        assert_eq!(names(dir.path()).len(), new.files.len(), "{stage:?}: {:?}", names(dir.path()));
    }
}

#[test]
fn an_export_stopped_after_the_commit_leaves_the_new_set() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.glb");
    write_glb(&scene(2.0), &path).unwrap();
    stopped_at(&path, 5.0, Stage::Committed);
    assert_eq!(texel(&path), 5.0, "the new .glb loads: all it names is in place");
    assert!(names(dir.path()).iter().all(|n| !n.starts_with('.')), "{:?}", names(dir.path()));
    // The previous set's pages are left over until the next export to this .glb.
    assert_eq!(names(dir.path()).len(), 6, "{:?}", names(dir.path()));
    let new = write_glb(&scene(5.0), &path).unwrap();
    assert_eq!(names(dir.path()).len(), new.files.len(), "{:?}", names(dir.path()));
}

#[test]
fn the_sweep_keeps_files_that_are_not_the_exports_own() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.glb");
    let other = dir.path().join("other.glb");
    write_glb(&scene(1.0), &other).unwrap();
    // A file the user named like a lightmap, but without a content hash.
    std::fs::write(dir.path().join("out.lightmap0.exr"), b"mine").unwrap();
    std::fs::write(dir.path().join("out.lightmap0.ktx2"), b"mine").unwrap();
    std::fs::write(dir.path().join(".out.glb.notes"), b"mine").unwrap();
    write_glb(&scene(2.0), &path).unwrap();
    write_glb(&scene(3.0), &path).unwrap();
    assert_eq!(texel(&other), 1.0, "another .glb's set is untouched");
    assert_eq!(std::fs::read(dir.path().join("out.lightmap0.exr")).unwrap(), b"mine");
    assert!(dir.path().join(".out.glb.notes").is_file());
    assert_eq!(std::fs::read(dir.path().join("out.lightmap0.ktx2")).unwrap(), b"mine");
    assert_eq!(names(dir.path()).len(), 4 + 4 + 3, "{:?}", names(dir.path()));
}

#[test]
fn a_failed_export_removes_its_temporary_files_and_keeps_the_previous_set() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.glb");
    let old = write_glb(&scene(2.0), &path).unwrap();
    // The .glb's temporary name is taken by a folder: its write fails after the sidecars'.
    let blocker = dir.path().join(format!(".out.glb.{}.tmp", std::process::id()));
    std::fs::create_dir(&blocker).unwrap();
    let e = write_glb(&scene(5.0), &path).unwrap_err().to_string();
    assert!(e.starts_with(&path.display().to_string()), "{e}");
    std::fs::remove_dir(&blocker).unwrap();
    let mut want: Vec<String> =
        old.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    want.sort();
    assert_eq!(names(dir.path()), want, "the previous set alone");
    assert_eq!(texel(&path), 2.0);
}
