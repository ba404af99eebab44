//! The commands that load, bake and write scenes (`bake`, `demo`, `info`); those that draw
//! them are in [`render`]. The steps they share are in [`crate::steps`].

use crate::steps::*;
use crate::{BakeArgs, CameraArgs, DemoArgs, InfoArgs};
use anyhow::{bail, Context, Result};
use lumel_io::{fs::atomic, gltf::export as gltf_export};
use lumel_render::RenderOptions;

pub(crate) mod render;
pub use render::{compare, parse_size, render, view};
pub(crate) use render::{pick_camera, render_options, render_to_png};

pub fn bake(a: BakeArgs) -> Result<()> {
    if a.shard.shard.is_some() {
        if a.dump_atlas.is_some() || a.report.is_some() {
            bail!("--dump-atlas and --report go with lumel merge of the last pass or an unsharded bake, not with --shard");
        }
        return crate::shard::bake(&a.scene, &a.shard, &a.bake, &a.output, a.json);
    }
    if a.resume {
        if a.dump_atlas.is_some() || a.report.is_some() {
            bail!("--dump-atlas and --report do not go with --resume yet: bake without it for them");
        }
        return crate::resume::bake(&a.scene, &a.bake, (&a.output, &a.encoding.export()), a.json);
    }
    check_glb_output(&a.output)?;
    let staging = a.report.as_deref().map(crate::report::Staging::create).transpose()?;
    let mut clock = crate::report::Clock::start();
    let scene = clock.stage("load", || load_lit(&a.scene, &a.bake))?;
    let b = bake_atlas(&scene, &a.bake).map_err(in_scene(&a.scene))?;
    clock.bake(&b);
    if let Some(dir) = &a.dump_atlas {
        clock.stage("dump atlas", || dump_atlas(&b.scene, dir))?;
    }
    if let Some(s) = &staging {
        clock.stage("report images", || crate::report::write_images(s, &b))?;
    }
    clock.stage("export", || gltf_export::write_glb_with(&b.scene, &a.output, &a.encoding.export()))?;
    if let Some(s) = staging {
        crate::report::finish(s, &a, &b, &clock.finish())?;
    }
    let report = b.report;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else if !a.bake.quiet {
        eprintln!("{}", summary(&report));
        eprintln!("wrote {}", a.output.display());
        if let Some(dir) = &a.report {
            eprintln!("wrote {}", dir.join("index.html").display());
        }
    }
    Ok(())
}

pub fn demo(a: DemoArgs) -> Result<()> {
    let size = parse_size(&a.size)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: cannot create folder", a.out.display()))?;
    let scene = load("builtin:cloister", &a.bake.load)?;
    let (baked, report) = bake_scene(&scene, &a.bake)?;
    gltf_export::write_glb(&baked, &a.out.join("demo.glb"))?;
    dump_atlas(&baked, &a.out)?;
    let camera =
        pick_camera(&baked, &CameraArgs { camera: None, look_from: None, look_at: None, fov: 50.0 })?;
    let opts = render_options(&baked, None, false, 0.0)?;
    render_to_png(&baked, &camera, size, &opts, &a.out.join("demo.png"))?;
    // The paper's figure 20: the water, the car and the chrome ball, then 4 s later.
    let fountain = baked.cameras.iter().find(|c| c.name == "fountain").context("no fountain camera")?;
    for (t, name) in [(0.0, "demo-reflections.png"), (4.0, "demo-reflections-4s.png")] {
        render_to_png(&baked, fountain, size, &RenderOptions { time: t, ..opts.clone() }, &a.out.join(name))?;
    }
    if let Some(dir) = &a.gallery {
        crate::gallery::write(dir, size, &a.bake, &baked)?;
        println!("wrote the gallery to {}/index.md", dir.display());
    }
    let text = summary(&report);
    let json = serde_json::json!({ "scene": "builtin:cloister", "report": report, "summary": text });
    atomic::write(&a.out.join("summary.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    println!("{text}");
    println!(
        "wrote {}/{{demo.glb, demo.png, demo-reflections.png, demo-reflections-4s.png, atlas-*.png, atlas-*.exr, summary.json}}",
        a.out.display()
    );
    Ok(())
}

pub fn info(a: InfoArgs) -> Result<()> {
    let scene = load_lit(&a.scene, &a.bake)?;
    let start = std::time::Instant::now();
    let atlas = layout(&scene, &a.bake).map_err(in_scene(&a.scene))?;
    let layout_seconds = start.elapsed().as_secs_f64();
    let texels: u64 = atlas.pages.iter().map(|p| p.texel_count() as u64).sum();
    let mut info = serde_json::json!({
        "scene": scene.name,
        "triangles": scene.triangle_count(),
        "degenerate_triangles": scene.degenerate_triangles,
        "materials": scene.materials.len(),
        "lights": scene.lights.len(),
        "cameras": scene.cameras.len(),
        "batches": atlas.scene.meshes.len(),
        "pages": atlas.pages.len(),
        "page_sizes": atlas.pages.iter().map(|p| format!("{}x{}", p.width, p.height)).collect::<Vec<_>>(),
        "uv2": match &atlas.uv2 {
            None => "generate".to_string(),
            Some(r) if r.fell_back => "generate (fallback: the file's TEXCOORD_1 failed the check)".into(),
            Some(_) => "from-file (TEXCOORD_1)".into(),
        },
        "atlas": if atlas.uv2.as_ref().is_some_and(|r| !r.fell_back) { "from-file" } else { a.bake.atlas.as_str() },
        "charts": atlas.charts,
        "texels": texels,
        "covered_texels": atlas.covered_texels,
        "utilisation": (atlas.utilisation() * 1000.0).round() / 1000.0,
        "layout_seconds": (layout_seconds * 1000.0).round() / 1000.0,
        "vertices_in": atlas.vertices_in,
        "vertices_out": atlas.vertices_out,
    });
    if let (Some(r), Some(map)) = (&atlas.uv2, info.as_object_mut()) {
        map.insert("uv2_check".into(), r.summary().into());
        map.insert("uv2_problems".into(), r.lines().into());
    }
    if let (Some(p), Some(map)) = (&scene.light_probes, info.as_object_mut()) {
        let invalid = p.probes.iter().filter(|p| !p.valid).count();
        let grids: Vec<String> = p
            .grids
            .iter()
            .map(|g| format!("{}: {}×{}×{}", g.name, g.counts.x, g.counts.y, g.counts.z))
            .collect();
        map.insert(
            "light_probes".into(),
            serde_json::json!({ "probes": p.probes.len(), "invalid": invalid, "grids": grids }),
        );
    }
    let presets = preset_names(&a.scene, &a.bake.load)?;
    if let (false, Some(map)) = (presets.is_empty(), info.as_object_mut()) {
        map.insert("presets".into(), presets.into());
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else if let Some(map) = info.as_object() {
        for (k, v) in map {
            println!("{k:>22}: {v}");
        }
    }
    Ok(())
}
