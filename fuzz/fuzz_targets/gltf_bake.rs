//! Structure-aware: a glTF scene built from the bytes (`gen_gltf`: meshes, materials, nodes,
//! KHR lights, lumel's extras; one draw in `GLTF_BAKE_ODDS` outside its range), loaded, laid out on small
//! pages and baked with one sample, then written. The property of the scene property test:
//! every step either fails with an error or passes, and a written file is one lumel reads back
//! with every lightmap texel finite and non-negative. A failed write leaves no file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumel_atlas::{AtlasSettings, ChartSettings, TexelDensity};
use lumel_bake::{BakeSettings, Baker, ProbeSettings, Resources, Samples};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let mut u = arbitrary::Unstructured::new(data);
    let Ok(g) = lumel_fuzz::gen_gltf::scene(&mut u, lumel_fuzz::GLTF_BAKE_ODDS) else { return };
    let files = lumel_io::MemoryFiles::new();
    let name = Path::new("fuzz.glb");
    let Ok(scene) = lumel_io::gltf::import::load_from_memory(name, &g.glb, files, lumel_fuzz::MAX_MEMORY) else {
        return;
    };
    let one = Samples { min: 1, max: 1, target: 0.0 };
    let settings = BakeSettings {
        direct_samples: one,
        indirect_samples: one,
        bounces: 1,
        probes: Some(ProbeSettings { max_probes: 64, rays: 64, ..Default::default() }),
        ..Default::default()
    };
    // Few texels (1 k to 16 k a scene, 128-texel pages), so a run is a few milliseconds.
    let density = TexelDensity { per_metre: 10.0, min_texels: 1 << 10, max_texels: 1 << 14 };
    let atlas = AtlasSettings::Charts(ChartSettings { max_page_size: 128, density, ..Default::default() });
    let resources = Resources { threads: Some(1), ..Default::default() };
    let Ok(baked) = Baker::new(settings).with_atlas(atlas).with_resources(resources).bake(&scene) else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out.glb");
    if lumel_io::gltf::export::write_glb(&baked.scene, &out).is_err() {
        let left: Vec<_> = std::fs::read_dir(dir.path()).expect("the folder").collect();
        assert!(left.is_empty(), "a failed write left {left:?}");
        return;
    }
    let back = lumel_io::gltf::import::load(&out).unwrap_or_else(|e| panic!("lumel cannot read its output: {e}"));
    for page in &back.lightmaps {
        let bad = page.texels.iter().flatten().find(|x| !x.is_finite() || **x < 0.0);
        assert!(bad.is_none(), "a written lightmap texel is {bad:?}");
    }
});
