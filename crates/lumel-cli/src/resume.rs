//! `lumel bake --resume`: a bake checkpointed into `OUT.resume/` beside the output
//! ([`lumel_bake::resume`]); run again after an interruption, it continues from what it
//! finished. The folder is removed once the .glb is written.

use crate::progress::BakeProgress;
use crate::shard::{prepared, settings_json};
use crate::steps::{check_glb_output, in_scene, layout, summary};
use crate::BakeOptions;
use anyhow::{Context, Result};
use lumel_bake::resume::{self, ResumeReport};
use lumel_bake::shard::{self, BakeId};
use lumel_io::gltf::export as gltf_export;
use std::path::Path;
use std::time::Instant;

/// What the run did, for `--json`.
#[derive(serde::Serialize)]
struct Report {
    #[serde(flatten)]
    resume: ResumeReport,
    #[serde(flatten)]
    bake: lumel_bake::BakeReport,
}

/// `lumel bake <scene> -o out.glb --resume`.
pub fn bake(
    scene_spec: &str,
    opts: &BakeOptions,
    (out, export): (&Path, &gltf_export::ExportOptions),
    json: bool,
) -> Result<()> {
    let start = Instant::now();
    check_glb_output(out)?;
    let settings = opts.bake_settings()?;
    let scene = prepared(scene_spec, opts)?;
    let hash = shard::scene_hash(&scene);
    let atlas = layout(&scene, opts).map_err(in_scene(scene_spec))?;
    drop(scene);
    let bake = BakeId::new(scene_spec, hash, settings_json(opts)?, settings.passes());
    let dir = resume::checkpoint_dir(out);
    let progress = BakeProgress::new(opts.quiet);
    let tick = |d, t| progress.update(d, t);
    let result = resume::bake(&atlas, &settings, &opts.resources(), &bake, &dir, &tick);
    progress.finish();
    let (pages, report, counts) = result?;
    let (scene, mut report) = lumel_bake::finish_scene(&atlas, pages, report, &settings);
    gltf_export::write_glb_with(&scene, out, export)?;
    std::fs::remove_dir_all(&dir).with_context(|| format!("{}: cannot remove", dir.display()))?;
    report.seconds = start.elapsed().as_secs_f64();
    if json {
        println!("{}", serde_json::to_string_pretty(&Report { resume: counts, bake: report })?);
    } else if !opts.quiet {
        eprintln!("{}", summary(&report));
        eprintln!(
            "{} parts baked, {} reused from {}",
            counts.parts_baked,
            counts.parts_reused,
            dir.display()
        );
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}
