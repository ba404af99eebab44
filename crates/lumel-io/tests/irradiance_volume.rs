//! Each baked probe grid as a Bevy irradiance volume KTX2 beside the .glb (layout of
//! bevy_pbr 0.19's irradiance_volume.wgsl), and the .glb with `LUMEL_light_probes` passing the
//! Khronos glTF-Validator.

mod common;

use common::triangle_scene;
use glam::{UVec3, Vec3};
use lumel_io::codec::irradiance_volume::{bevy_voxels, texel, SIDES};
use lumel_io::gltf::export::write_glb;
use lumel_scene::light_probes::{LightProbe, LightProbes, ProbeGrid};
use lumel_scene::*;
use std::path::Path;
use std::process::Command;

/// One grid of `counts` over [0, 3] × [0, 2] × [0, 4] whose probes each have their own
/// constant, x, y and z terms (and a little of band 2), plus one hand-placed probe.
fn grid(counts: UVec3) -> LightProbes {
    let g =
        ProbeGrid { name: "room".into(), min: Vec3::ZERO, max: Vec3::new(3.0, 2.0, 4.0), counts, first: 0 };
    let n = g.len();
    let probes = (0..=n)
        .map(|i| {
            let f = i as f32;
            let mut sh = [Vec3::ZERO; 9];
            sh[0] = Vec3::new(20.0 + f, 30.0 + 2.0 * f, 40.0 - f);
            sh[1] = Vec3::new(2.0 + 0.1 * f, -3.0, 1.0); // y
            sh[2] = Vec3::new(-1.0, 0.5 * f - 5.0, 2.0); // z
            sh[3] = Vec3::new(4.0 - 0.2 * f, 1.5, -2.5); // x
            sh[6] = Vec3::splat(0.7); // 3z² − 1
            sh[8] = Vec3::new(-0.4, 0.3, 0.2); // x² − y²
            let position = if i < n { g.point(UVec3::new(i as u32 % 3, 0, 0)) } else { Vec3::splat(1.0) };
            LightProbe { position, sh, valid: true }
        })
        .collect();
    let visibility = vec![[1.0, 1.0]; n + 1];
    LightProbes { grids: vec![g], probes, first_point: n, resolution: 1, visibility }
}

/// The .ktx2 the export writes for `lp`'s grid 0, read back: (header, level 0 as f32 RGBA).
fn exported(dir: &Path, lp: &LightProbes) -> (ktx2::Header, Vec<[f32; 4]>) {
    let mut scene = triangle_scene("volume");
    scene.light_probes = Some(lp.clone());
    let path = dir.join("volume.glb");
    let report = write_glb(&scene, &path).unwrap();
    let file = report.files.iter().find(|f| f.to_string_lossy().contains(".irradiance0.")).unwrap();
    let bytes = std::fs::read(file).unwrap();
    let reader = ktx2::Reader::new(&bytes[..]).unwrap();
    assert!(reader.basic_dfd().is_some(), "a Basic DFD");
    assert_eq!(reader.transfer_function(), Some(ktx2::TransferFunction::Linear));
    let level = reader.levels().next().unwrap();
    assert_eq!(level.data.len() as u64, level.uncompressed_byte_length);
    let halves: Vec<f32> =
        level.data.chunks_exact(2).map(|c| half::f16::from_le_bytes([c[0], c[1]]).to_f32()).collect();
    (reader.header(), halves.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect())
}

fn at(texels: &[[f32; 4]], dims: UVec3, t: UVec3) -> Vec3 {
    let texel = texels[(t.x + dims.x * (t.y + dims.y * t.z)) as usize];
    assert_eq!(texel[3], 1.0, "alpha");
    Vec3::new(texel[0], texel[1], texel[2])
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().cmple(b.abs() * 1e-3 + 1e-3).all()
}

#[test]
fn a_grid_is_a_bevy_irradiance_volume() {
    let dir = tempfile::tempdir().unwrap();
    let counts = UVec3::new(3, 2, 4);
    let mut lp = grid(counts);
    let hole = lp.grids[0].index(UVec3::new(1, 1, 2));
    lp.probes[hole].valid = false;
    let (header, texels) = exported(dir.path(), &lp);
    assert_eq!((header.pixel_width, header.pixel_height, header.pixel_depth), (3, 4, 12));
    assert_eq!(header.format, Some(ktx2::Format::R16G16B16A16_SFLOAT));
    assert_eq!((header.level_count, header.face_count, header.layer_count), (1, 1, 0));
    assert_eq!(header.supercompression_scheme, None);
    assert_eq!(texels.len(), 3 * 4 * 12);
    let dims = UVec3::new(3, 4, 12);

    let g = &lp.grids[0];
    // (x, y, z, side in +X, −X, +Y, −Y, +Z, −Z order) and where the shader reads it.
    for (c, side, expect) in [
        (UVec3::new(0, 0, 0), 0, UVec3::new(0, 0, 0)),
        (UVec3::new(2, 1, 3), 1, UVec3::new(2, 3, 3)),
        (UVec3::new(1, 0, 1), 2, UVec3::new(1, 0, 5)),
        (UVec3::new(0, 1, 2), 3, UVec3::new(0, 3, 6)),
        (UVec3::new(2, 0, 3), 4, UVec3::new(2, 0, 11)),
        (UVec3::new(1, 1, 0), 5, UVec3::new(1, 3, 8)),
    ] {
        assert_eq!(texel(counts, c, side), expect);
        let e = lp.irradiance(g.index(c), SIDES[side]);
        let got = at(&texels, dims, expect);
        assert!(close(got, e), "{c} side {side}: {got} vs {e}");
    }
    // Sides of one probe differ (the layout is not read the wrong way round by accident).
    let c = UVec3::new(2, 1, 3);
    let (px, nx) = (at(&texels, dims, texel(counts, c, 0)), at(&texels, dims, texel(counts, c, 1)));
    assert!((px - nx).length() > 1.0, "{px} {nx}");
    // The invalid probe shows the mean of its five valid neighbours on every side.
    let neighbours = [(0, 1, 2), (2, 1, 2), (1, 0, 2), (1, 1, 1), (1, 1, 3)];
    for (side, &d) in SIDES.iter().enumerate() {
        let mean =
            neighbours.iter().map(|&(x, y, z)| lp.irradiance(g.index(UVec3::new(x, y, z)), d)).sum::<Vec3>()
                / 5.0;
        let got = at(&texels, dims, texel(counts, UVec3::new(1, 1, 2), side));
        assert!(close(got, mean), "side {side}: {got} vs {mean}");
    }
}

#[test]
fn holes_without_valid_neighbours_take_the_nearest_valid_probe() {
    let counts = UVec3::new(4, 1, 1);
    let mut lp = grid(counts);
    lp.grids[0].max = Vec3::new(4.0, 1.0, 1.0);
    lp.probes[0].valid = false;
    lp.probes[1].valid = false;
    let (dims, texels) = bevy_voxels(&lp, &lp.grids[0]);
    assert_eq!(dims, UVec3::new(4, 2, 3));
    for (side, &d) in SIDES.iter().enumerate() {
        let nearest = lp.irradiance(2, d);
        // Probe 1 has valid neighbour 2; probe 0 has none, and probe 2 is the nearest valid one.
        for x in [0, 1] {
            let got = at(&texels, dims, texel(counts, UVec3::new(x, 0, 0), side));
            assert_eq!(got, nearest, "probe {x} side {side}");
        }
    }
    lp.probes.iter_mut().for_each(|p| p.valid = false);
    let (_, texels) = bevy_voxels(&lp, &lp.grids[0]);
    assert!(texels.iter().all(|t| *t == [0.0, 0.0, 0.0, 1.0]), "no valid probe: black");
}

/// Why the validator cannot run here, if it cannot; else the NODE_PATH to run it with.
fn validator() -> Result<String, String> {
    let home = std::env::var("HOME").unwrap_or_default();
    let ci = format!("{home}/.cache/lumel-ci/npm/node_modules");
    let node_path = std::env::var("NODE_PATH").ok().filter(|p| !p.is_empty()).unwrap_or(ci);
    let probe =
        Command::new("node").env("NODE_PATH", &node_path).args(["-e", "require('gltf-validator')"]).output();
    match probe {
        Err(e) => Err(format!("node not found ({e})")),
        Ok(o) if !o.status.success() => {
            Err(format!("npm package gltf-validator not found (NODE_PATH={node_path})"))
        }
        Ok(_) => Ok(node_path),
    }
}

#[test]
fn probes_pass_the_khronos_validator() {
    let node_path = match validator() {
        Ok(p) => p,
        Err(why) => {
            common::skip(&why);
            return;
        }
    };
    let dir = tempfile::tempdir().unwrap();
    let mut scene = triangle_scene("volume");
    let mut lp = grid(UVec3::new(3, 2, 4));
    lp.probes[5].valid = false;
    lp.resolution = 2;
    lp.visibility = vec![[0.5, 0.25]; lp.probes.len() * 4];
    scene.light_probes = Some(lp);
    scene.probe_volumes = vec![ProbeVolume {
        name: "room".into(),
        min: Vec3::ZERO,
        max: Vec3::new(3.0, 2.0, 4.0),
        spacing: Some(1.0),
    }];
    scene.probe_points = vec![ProbePoint { name: "desk".into(), position: Vec3::splat(1.0) }];
    let path = dir.path().join("probes.glb");
    write_glb(&scene, &path).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf_validate.js");
    let o = Command::new("node").env("NODE_PATH", node_path).arg(script).arg(&path).output().unwrap();
    let report = String::from_utf8_lossy(&o.stdout);
    println!("{report}");
    assert!(report.contains(&format!("{}: 0 errors", path.display())), "{report}");
    assert!(o.status.success(), "{report}{}", String::from_utf8_lossy(&o.stderr));
}
