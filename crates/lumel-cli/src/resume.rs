//! `lumel bake --resume`: a bake that checkpoints as it goes and, run again after an
//! interruption, continues from what it finished. The checkpoints are the sharded bake's own
//! files: each pass is baked as [`CHECKPOINTS`] local shards, each written as a part once done,
//! and merged into a state the next pass reads; a part or state already in the checkpoint
//! folder that belongs to this bake is reused. Sharded bakes give the bytes of an unsharded
//! one, so a resumed bake does too. The folder is removed once the .glb is written.

use crate::commands::{check_glb_output, layout, summary};
use crate::progress::BakeProgress;
use crate::shard::{prepared, settings_json};
use crate::BakeOptions;
use anyhow::{Context, Result};
use lumel_bake::shard::{self, BakeId, PartHeader, ShardId};
use lumel_io::gltf::export as gltf_export;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Parts a pass is cut into: what an interruption can lose at most is one of them.
pub const CHECKPOINTS: u32 = 8;

/// The checkpoint folder of the bake writing `out`: `out.glb.resume` beside it.
pub fn checkpoint_dir(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".resume");
    out.with_file_name(name)
}

/// What the run did, for `--json`.
#[derive(serde::Serialize)]
struct ResumeReport {
    parts_baked: u32,
    parts_reused: u32,
    states_reused: u32,
    #[serde(flatten)]
    bake: lumel_bake::BakeReport,
}

/// A part in the folder from an earlier run, if it is this bake's part `id` of `pass` over
/// `previous` (the state it read).
fn reusable(
    path: &Path,
    bake: &BakeId,
    pass: u32,
    id: ShardId,
    previous: Option<&str>,
) -> Option<PartHeader> {
    let h = shard::read_part_header(path).ok()?;
    let same = h.bake.difference(bake).is_none()
        && (h.pass, h.shard, h.shards) == (pass, id.index, id.count)
        && h.previous.as_ref().map(|p| p.id.as_str()) == previous;
    same.then_some(h)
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
    let atlas = layout(&scene, opts)?;
    drop(scene);
    let bake = BakeId::new(scene_spec, hash, settings_json(opts)?, settings.bounces);
    let dir = checkpoint_dir(out);
    std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    // A test hook: stop after this many parts are baked, as an interrupted run would.
    let stop_after: Option<u32> = std::env::var("LUMEL_RESUME_STOP_AFTER").ok().and_then(|v| v.parse().ok());
    let (mut baked, mut reused, mut states_reused) = (0, 0, 0);
    let mut previous: Option<(PathBuf, String)> = None;
    for pass in 0..settings.bounces + 1 {
        let state = previous.as_ref().map(|(p, _)| shard::read_state(p, &atlas, false)).transpose()?;
        let mut parts = Vec::new();
        let mut baked_now = false;
        for index in 0..CHECKPOINTS {
            let id = ShardId { index, count: CHECKPOINTS };
            let path = dir.join(format!("pass{pass}-{index}of{CHECKPOINTS}.lumelpart"));
            let prev_id = previous.as_ref().map(|(_, id)| id.as_str());
            let header = match reusable(&path, &bake, pass, id, prev_id) {
                Some(h) => {
                    reused += 1;
                    h
                }
                None => {
                    if stop_after == Some(baked) {
                        anyhow::bail!("stopped after {baked} parts (LUMEL_RESUME_STOP_AFTER)");
                    }
                    let prev = previous.as_ref().map(|(p, _)| p.as_path()).zip(state.as_ref());
                    let progress = BakeProgress::new(opts.quiet);
                    let r = shard::bake_shard(&atlas, &settings, &bake, id, pass, prev, &path, &|d, t| {
                        progress.update(d, t)
                    });
                    progress.finish();
                    r?;
                    baked += 1;
                    baked_now = true;
                    shard::read_part_header(&path)?
                }
            };
            parts.push((path, header));
        }
        let prev =
            previous.as_ref().map(|(p, _)| shard::read_state(p, &atlas, true).map(|s| (p.as_path(), s)));
        if pass == settings.bounces {
            let passes = shard::merge(&atlas, &settings, &parts, prev.transpose()?)?;
            let (pages, mut report) = shard::finish(&atlas, &settings, passes)?;
            report.vertices_in = atlas.vertices_in;
            report.vertices_out = atlas.vertices_out;
            let mut scene = lumel_bake::baked_scene(&atlas, pages);
            lumel_bake::light_billboards(&mut scene);
            crate::stall::write_glb(&scene, out, export)?;
            std::fs::remove_dir_all(&dir).with_context(|| format!("{}: cannot remove", dir.display()))?;
            report.seconds = start.elapsed().as_secs_f64();
            if json {
                let r =
                    ResumeReport { parts_baked: baked, parts_reused: reused, states_reused, bake: report };
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else if !opts.quiet {
                eprintln!("{}", summary(&report));
                eprintln!("{baked} parts baked, {reused} reused from {}", dir.display());
                eprintln!("wrote {}", out.display());
            }
            return Ok(());
        }
        let path = dir.join(format!("pass{pass}.lumelstate"));
        let id = match shard::read_state(&path, &atlas, false) {
            Ok(s) if !baked_now && s.check(&path, &bake, pass + 1).is_ok() => {
                states_reused += 1;
                s.id
            }
            _ => {
                let passes = shard::merge(&atlas, &settings, &parts, prev.transpose()?)?;
                shard::write_state(&path, &bake, &passes)?
            }
        };
        previous = Some((path, id));
    }
    anyhow::bail!("a bake has at least one pass")
}
