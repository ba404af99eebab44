//! A bake that checkpoints as it goes and, run again after an interruption, continues from
//! what it finished. The checkpoints are the sharded bake's own files ([`crate::shard`]): each
//! pass is baked as [`CHECKPOINTS`] local shards, each written as a part once done, and merged
//! into a state the next pass reads; a part or state already in the folder that belongs to
//! this bake is reused. Sharded bakes give the bytes of an unsharded one, so a resumed bake
//! does too.

use crate::shard::{self, BakeId, PartHeader, ShardError, ShardId};
use crate::{BakeReport, BakeSettings, Resources};
use lumel_atlas::Atlas;
use lumel_scene::Lightmap;
use std::path::{Path, PathBuf};

/// Parts a pass is cut into: what an interruption can lose at most is one of them.
pub const CHECKPOINTS: u32 = 8;

/// What a resumed bake did with its checkpoints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct ResumeReport {
    /// Parts baked by this run.
    pub parts_baked: u32,
    /// Parts an earlier run had baked.
    pub parts_reused: u32,
    /// Merged pass states an earlier run had written.
    pub states_reused: u32,
}

/// The checkpoint folder of a bake writing `out`: `out.resume` beside it.
pub fn checkpoint_dir(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".resume");
    out.with_file_name(name)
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

/// With the `test-hooks` feature, `LUMEL_RESUME_STOP_AFTER=N` stops a bake after N parts, as
/// an interrupted run would.
fn stop_after() -> Option<u32> {
    #[cfg(feature = "test-hooks")]
    return std::env::var("LUMEL_RESUME_STOP_AFTER").ok().and_then(|v| v.parse().ok());
    #[cfg(not(feature = "test-hooks"))]
    None
}

/// Bakes `atlas` checkpointed in `dir` (created if missing), reusing what an earlier run of
/// the same bake left there: the pages, the bake's figures and what was reused. `progress`
/// is called per part as its tiles finish. The folder is left in place; remove it once the
/// result is safely written.
///
/// ```
/// use lumel_bake::{resume, shard, BakeSettings, Baker, Resources};
///
/// let scene = lumel_builtin::load("cornell-points").unwrap();
/// let settings = BakeSettings::direct_only();
/// let charts = lumel_atlas::ChartSettings { texel_size: Some(0.05), ..Default::default() };
/// let baker = Baker::new(settings.clone()).with_atlas(lumel_atlas::AtlasSettings::Charts(charts));
/// let atlas = baker.layout(&scene).unwrap();
/// let id = shard::BakeId::new("builtin:cornell-points", shard::scene_hash(&scene), "{}".into(), settings.passes());
/// let dir = std::env::temp_dir().join(format!("lumel-resume-doc-{}", std::process::id()));
/// let bake = || resume::bake(&atlas, &settings, &Resources::default(), &id, &dir, &|_, _| {}).unwrap();
/// let (pages, _, first) = bake();
/// assert_eq!(first.parts_baked, resume::CHECKPOINTS);
/// // Run again (as after an interruption): every part is already there.
/// let (again, _, second) = bake();
/// assert_eq!((second.parts_baked, second.parts_reused), (0, resume::CHECKPOINTS));
/// assert_eq!(pages[0].texels, again[0].texels);
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn bake(
    atlas: &Atlas,
    settings: &BakeSettings,
    resources: &Resources,
    bake: &BakeId,
    dir: &Path,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport, ResumeReport), ShardError> {
    std::fs::create_dir_all(dir).map_err(|e| ShardError::file(dir, format!("cannot create folder: {e}")))?;
    let stop_after = stop_after();
    let mut counts = ResumeReport::default();
    let mut previous: Option<(PathBuf, String)> = None;
    for pass in 0..settings.passes() {
        let state = previous.as_ref().map(|(p, _)| shard::read_state(p, atlas, false)).transpose()?;
        let mut parts = Vec::new();
        let mut baked_now = false;
        for index in 0..CHECKPOINTS {
            let id = ShardId { index, count: CHECKPOINTS };
            let path = dir.join(format!("pass{pass}-{index}of{CHECKPOINTS}.lumelpart"));
            let prev_id = previous.as_ref().map(|(_, id)| id.as_str());
            let header = match reusable(&path, bake, pass, id, prev_id) {
                Some(h) => {
                    counts.parts_reused += 1;
                    h
                }
                None => {
                    if stop_after == Some(counts.parts_baked) {
                        let n = counts.parts_baked;
                        return Err(ShardError::Set(format!(
                            "stopped after {n} parts (LUMEL_RESUME_STOP_AFTER)"
                        )));
                    }
                    let prev = previous.as_ref().map(|(p, _)| p.as_path()).zip(state.as_ref());
                    let job = shard::Job { atlas, settings, resources, bake };
                    shard::bake_shard(&job, id, pass, prev, &path, progress)?;
                    counts.parts_baked += 1;
                    baked_now = true;
                    shard::read_part_header(&path)?
                }
            };
            parts.push((path, header));
        }
        let prev =
            previous.as_ref().map(|(p, _)| shard::read_state(p, atlas, true).map(|s| (p.as_path(), s)));
        if pass + 1 == settings.passes() {
            let passes = shard::merge(atlas, settings, &parts, prev.transpose()?)?;
            let (pages, report) = shard::finish(atlas, settings, resources, passes)?;
            return Ok((pages, report, counts));
        }
        let path = dir.join(format!("pass{pass}.lumelstate"));
        let id = match shard::read_state(&path, atlas, false) {
            Ok(s) if !baked_now && s.check(&path, bake, pass + 1).is_ok() => {
                counts.states_reused += 1;
                s.id
            }
            _ => {
                let passes = shard::merge(atlas, settings, &parts, prev.transpose()?)?;
                shard::write_state(&path, bake, &passes)?
            }
        };
        previous = Some((path, id));
    }
    Err(ShardError::Set("a bake has at least one pass".into()))
}
