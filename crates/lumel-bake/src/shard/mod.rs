//! Sharded bakes: one bake split over independent processes (scheduler array tasks), merged
//! into the same bytes a single process writes.
//!
//! Every shard lays the scene out and cuts the same tiles, then deals them to shards by
//! estimated cost ([`Plan`]), so no coordination is needed: shard i of n bakes its tiles of one
//! pass and writes a part file ([`part`]). Pass 0 is direct light; pass 1, the final gather,
//! reads the filled pages of pass 0 (and the indirect cache every shard solves from them), so
//! it needs a barrier: the parts of pass 0 are merged into a state file ([`state`]) that every
//! shard of pass 1 reads. Merging the
//! last pass's parts runs what follows the integrator once (AO and directional pages,
//! denoising, seams) and gives the pages of an unsharded bake, bit for bit: a texel's samples
//! are hashed from (page, texel, pass), never from the order or the process that bakes it.
//!
//! Every file names its bake ([`BakeId`]: lumel version, scene content hash, settings,
//! passes), so a merge refuses parts of another scene or settings, and a missing or repeated
//! shard.

mod format;
mod hash;
mod part;
mod state;

use crate::tiles::{tiles, Tile};
use crate::BakeError;
use lumel_atlas::Atlas;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::path::{Path, PathBuf};

pub use hash::scene_hash;
pub use part::{bake_shard, finish, merge, read_part_header, PartHeader, Previous, ShardReport};
pub use state::{read_state, write_state, State, StateHeader};

/// Version of the part and state layout.
pub const FORMAT: u32 = 1;

#[derive(Debug, thiserror::Error)]
/// Why a sharded or checkpointed bake failed.
pub enum ShardError {
    /// A part or state file that cannot be read or written, or does not belong.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A problem with the set of parts as a whole (a missing shard).
    #[error("{0}")]
    Set(String),
    /// The bake itself failed.
    #[error(transparent)]
    Bake(#[from] BakeError),
}

impl ShardError {
    /// A [`ShardError::File`] about `path`.
    pub fn file(path: &Path, message: impl Into<String>) -> Self {
        Self::File { path: path.display().to_string(), message: message.into() }
    }
}

/// What every shard of one bake shares: the layout, the settings, the resources of this
/// process and the bake's identity.
#[derive(Clone, Copy)]
pub struct Job<'a> {
    /// The scene's layout, the same in every shard.
    pub atlas: &'a Atlas,
    /// What the bake computes.
    pub settings: &'a crate::BakeSettings,
    /// What this process may use.
    pub resources: &'a crate::Resources,
    /// The bake the parts belong to.
    pub bake: &'a BakeId,
}

/// Shard `index` of `count` (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardId {
    /// This shard, below `count`.
    pub index: u32,
    /// Shards of the pass.
    pub count: u32,
}

impl std::fmt::Display for ShardId {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What identifies one bake. Every part and state file carries it; merge wants them equal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BakeId {
    /// Version of the lumel that baked.
    pub lumel: String,
    /// The scene as the command line named it (what merge loads again).
    pub scene: String,
    /// [`scene_hash`] of the scene as baked (its sky override applied).
    pub scene_hash: String,
    /// The bake and layout settings, as the caller describes them (compared, not read here).
    pub settings: serde_json::Value,
    /// Passes over the texels ([`BakeSettings::passes`](crate::BakeSettings::passes)).
    pub passes: u32,
}

impl BakeId {
    /// The bake of `scene` (as named, with content hash `scene_hash`) with `settings` (as the
    /// caller records them) in `passes` passes.
    pub fn new(scene: &str, scene_hash: String, settings: serde_json::Value, passes: u32) -> Self {
        let lumel = env!("CARGO_PKG_VERSION").to_string();
        Self { lumel, scene: scene.to_string(), scene_hash, settings, passes }
    }

    /// How `other` differs from this bake, `None` when it is the same. The scene's name as
    /// given may differ (another mount point): the content hash decides.
    pub fn difference(&self, other: &BakeId) -> Option<String> {
        if self.scene_hash != other.scene_hash {
            return Some(format!(
                "a different scene ('{}', content hash {}…, not '{}', {}…)",
                other.scene,
                short(&other.scene_hash),
                self.scene,
                short(&self.scene_hash)
            ));
        }
        if self.settings != other.settings {
            return Some(format!(
                "different settings ({})",
                settings_difference(&self.settings, &other.settings)
            ));
        }
        if self.passes != other.passes {
            return Some(format!("{} passes, not {}", other.passes, self.passes));
        }
        if self.lumel != other.lumel {
            return Some(format!("baked by lumel {}, not {}", other.lumel, self.lumel));
        }
        None
    }
}

/// The first 12 characters of a hash, for messages.
pub fn short(hash: &str) -> String {
    hash.chars().take(12).collect()
}

/// The most shards a bake is cut into.
pub const MAX_SHARDS: u32 = 1 << 20;

/// The keys whose values differ, `key: theirs, not ours`.
fn settings_difference(ours: &serde_json::Value, theirs: &serde_json::Value) -> String {
    let (Some(a), Some(b)) = (ours.as_object(), theirs.as_object()) else {
        return format!("{theirs}, not {ours}");
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let none = serde_json::Value::Null;
    let diffs: Vec<String> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("{k}: {}, not {}", b.get(k).unwrap_or(&none), a.get(k).unwrap_or(&none)))
        .collect();
    diffs.join("; ")
}

/// The tiles of a bake dealt to `count` shards: each tile, heaviest first, goes to the shard
/// with the least estimated cost so far (ties to the lower index), so shards get about equal
/// work and a mix of every page. Every process computes the same plan from the same atlas.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Every tile of the bake, in page order.
    pub tiles: Vec<Tile>,
    /// Estimated cost of each tile.
    pub cost: Vec<u64>,
    /// The shard of each tile.
    pub shard_of: Vec<u32>,
    /// Shards dealt to.
    pub count: u32,
}

/// Estimated cost of a tile: its texels a triangle owns (the others cost nothing), as every
/// owned texel takes the same sample budget before adaptive rounds.
pub fn tile_cost(atlas: &Atlas, tile: &Tile) -> u64 {
    let page = &atlas.pages[tile.page as usize];
    let mut n = 0;
    for y in tile.y..tile.y + tile.height {
        for x in tile.x..tile.x + tile.width {
            n += page.owner(x, y).is_some() as u64;
        }
    }
    n
}

impl Plan {
    /// Deals the tiles of `atlas` (of `tile_size` texels) to `count` shards.
    pub fn new(atlas: &Atlas, tile_size: u32, count: u32) -> Self {
        let count = count.max(1);
        let tiles = tiles(&atlas.pages, tile_size);
        let cost: Vec<u64> = tiles.iter().map(|t| tile_cost(atlas, t)).collect();
        let mut order: Vec<usize> = (0..tiles.len()).collect();
        order.sort_by_key(|&i| (Reverse(cost[i]), i));
        // Least-loaded first, then the lower index.
        let mut load: BinaryHeap<Reverse<(u64, u32)>> = (0..count).map(|s| Reverse((0, s))).collect();
        let mut shard_of = vec![0u32; tiles.len()];
        for i in order {
            let Some(Reverse((l, s))) = load.pop() else { break };
            shard_of[i] = s;
            load.push(Reverse((l + cost[i], s)));
        }
        Self { tiles, cost, shard_of, count }
    }

    /// Indices of the tiles of `shard`, in bake order.
    pub fn tiles_of(&self, shard: u32) -> Vec<usize> {
        (0..self.tiles.len()).filter(|&i| self.shard_of[i] == shard).collect()
    }

    /// Estimated cost of `shard`'s tiles.
    pub fn cost_of(&self, shard: u32) -> u64 {
        self.tiles_of(shard).iter().map(|&i| self.cost[i]).sum()
    }

    /// Estimated cost of every tile.
    pub fn total_cost(&self) -> u64 {
        self.cost.iter().sum()
    }
}

/// Checks that `parts` (file, header) are one whole set: the same bake, pass, shard count and
/// previous state, each shard exactly once.
pub fn check_set(parts: &[(PathBuf, PartHeader)]) -> Result<(), ShardError> {
    let Some((first_path, first)) = parts.first() else {
        return Err(ShardError::Set("no part files given".into()));
    };
    for (path, h) in parts {
        let other = |what: String| {
            ShardError::file(path, format!("not from the same bake as {}: {what}", first_path.display()))
        };
        if let Some(d) = first.bake.difference(&h.bake) {
            return Err(other(d));
        }
        if h.pass != first.pass {
            return Err(other(format!("pass {}, not {}", h.pass, first.pass)));
        }
        if h.shards != first.shards {
            return Err(other(format!("one of {} shards, not {}", h.shards, first.shards)));
        }
        if h.previous.as_ref().map(|p| &p.id) != first.previous.as_ref().map(|p| &p.id) {
            return Err(other("baked over another merged state of the previous pass".into()));
        }
    }
    let n = first.shards;
    if n == 0 || n > MAX_SHARDS {
        return Err(ShardError::file(first_path, format!("{n} shards (expected 1 to {MAX_SHARDS})")));
    }
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n as usize];
    for (path, h) in parts {
        let Some(slot) = seen.get_mut(h.shard as usize) else {
            return Err(ShardError::file(path, format!("shard {} is out of range 0..{n}", h.shard)));
        };
        if let Some(before) = slot {
            return Err(ShardError::file(
                path,
                format!(
                    "shard {}/{n} of pass {} is given twice (also {})",
                    h.shard,
                    h.pass,
                    before.display()
                ),
            ));
        }
        *slot = Some(path);
    }
    let missing: Vec<String> =
        seen.iter().enumerate().filter(|(_, p)| p.is_none()).map(|(i, _)| i.to_string()).collect();
    if !missing.is_empty() {
        let given: Vec<String> =
            parts.iter().map(|(p, h)| format!("{} ({})", p.display(), h.shard)).collect();
        return Err(ShardError::Set(format!(
            "pass {}: shard{} {} of {n} missing; the parts given are {}",
            first.pass,
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            given.join(", ")
        )));
    }
    Ok(())
}
