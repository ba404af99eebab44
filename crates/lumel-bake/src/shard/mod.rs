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
//!
//! Two shards of a direct-light bake (one pass), merged, give the pages of a bake in one
//! process:
//!
//! ```
//! use lumel_bake::{shard, BakeSettings, Baker, Resources};
//!
//! let scene = lumel_builtin::load("cornell-points").unwrap();
//! let settings = BakeSettings::direct_only();
//! let charts = lumel_atlas::ChartSettings { texel_size: Some(0.05), ..Default::default() };
//! let baker = Baker::new(settings.clone()).with_atlas(lumel_atlas::AtlasSettings::Charts(charts));
//! let atlas = baker.layout(&scene).unwrap();
//! let resources = Resources::default();
//! let id = shard::BakeId::new("builtin:cornell-points", shard::scene_hash(&scene), "{}".into(), settings.passes());
//! let job = shard::Job { atlas: &atlas, settings: &settings, resources: &resources, bake: &id };
//! let dir = std::env::temp_dir().join(format!("lumel-shard-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let mut parts = Vec::new();
//! for index in 0..2 {
//!     let path = dir.join(format!("part{index}"));
//!     shard::bake_shard(&job, shard::ShardId { index, count: 2 }, 0, None, &path, &|_, _| {}).unwrap();
//!     parts.push((path.clone(), shard::read_part_header(&path).unwrap()));
//! }
//! let passes = shard::merge(&atlas, &settings, &parts, None).unwrap();
//! let (pages, _report) = shard::finish(&atlas, &settings, &resources, passes).unwrap();
//! let whole = baker.bake(&scene).unwrap();
//! for (a, b) in pages.iter().zip(&whole.scene.lightmaps) {
//!     assert_eq!(a.texels, b.texels);
//! }
//! std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod error;
mod format;
mod hash;
mod job;
mod part;
mod plan;
mod state;

pub use error::ShardError;
pub use hash::scene_hash;
pub use job::{short, BakeId, Job, ShardId, FORMAT, MAX_SHARDS};
pub use part::{bake_shard, check_set, finish, merge, read_part_header, PartHeader, Previous, ShardReport};
pub use plan::{tile_cost, Plan};
pub use state::{read_state, write_state, State, StateHeader};
