//! What the files of one sharded bake share: the job, the shard, the bake's identity.

use lumel_atlas::Atlas;
use serde::{Deserialize, Serialize};

/// Version of the part and state layout (2: texel records carry runtime light and shadowmask).
pub const FORMAT: u32 = 2;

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
    /// [`scene_hash`](super::scene_hash) of the scene as baked (its sky override applied).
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
