//! The shard plan and the library side of a sharded bake: every tile dealt once, costs
//! balanced, and parts merged through a state file give the unsharded pages bit for bit.

use lumel_atlas::{layout, Atlas, AtlasSettings, ChartSettings};
use lumel_bake::shard::{self, BakeId, Plan, ShardId};
use lumel_bake::{bake_with, BakeSettings, Resources, Samples};
use std::path::PathBuf;

fn cornell(texel: f32) -> Atlas {
    let scene = lumel_builtin::load("cornell").unwrap();
    layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(texel), ..Default::default() }))
        .unwrap()
}

#[test]
fn the_plan_deals_every_tile_once_and_balances_the_cost() {
    let atlas = cornell(0.01);
    for count in [1, 2, 3, 7, 64, 1000] {
        let plan = Plan::new(&atlas, 16, count);
        let mut dealt: Vec<usize> = (0..count).flat_map(|s| plan.tiles_of(s)).collect();
        dealt.sort();
        assert_eq!(dealt, (0..plan.tiles.len()).collect::<Vec<_>>(), "{count} shards: each tile once");
        let costs: Vec<u64> = (0..count).map(|s| plan.cost_of(s)).collect();
        assert_eq!(costs.iter().sum::<u64>(), plan.total_cost());
        let heaviest = *plan.cost.iter().max().unwrap();
        let (lo, hi) = (*costs.iter().min().unwrap(), *costs.iter().max().unwrap());
        assert!(hi - lo <= heaviest, "{count} shards: costs {lo}..{hi}, a tile costs up to {heaviest}");
        // Every process gets the same plan.
        assert_eq!(plan.shard_of, Plan::new(&atlas, 16, count).shard_of);
    }
    // The cost is the owned texels: empty tiles cost nothing.
    let plan = Plan::new(&atlas, 16, 1);
    let owned: u64 = atlas
        .pages
        .iter()
        .map(|p| {
            (0..p.height)
                .flat_map(|y| (0..p.width).map(move |x| (x, y)))
                .filter(|&(x, y)| p.owner(x, y).is_some())
                .count() as u64
        })
        .sum();
    assert_eq!(plan.total_cost(), owned);
}

#[test]
fn parts_merged_through_a_state_give_the_unsharded_pages() {
    let atlas = cornell(0.03);
    let settings = BakeSettings {
        tile_size: 8,
        bounces: 1,
        direct_samples: Samples { min: 2, max: 8, target: 0.05 },
        indirect_samples: Samples { min: 2, max: 8, target: 0.15 },
        ..Default::default()
    };
    let resources = Resources { threads: Some(1), ..Default::default() };
    let (want, report) = bake_with(&atlas, &settings, &resources, &|_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let id = BakeId::new(
        "builtin:cornell",
        shard::scene_hash(&atlas.scene),
        serde_json::json!({"test": 1}),
        settings.passes(),
    );
    let n = 3;
    let bake_pass = |pass: u32, previous: Option<(&std::path::Path, &shard::State)>| {
        let mut parts = Vec::new();
        for index in 0..n {
            let path = dir.path().join(format!("pass{pass}-{index}"));
            let job = shard::Job { atlas: &atlas, settings: &settings, resources: &resources, bake: &id };
            let r = shard::bake_shard(&job, ShardId { index, count: n }, pass, previous, &path, &|_, _| {})
                .unwrap();
            assert_eq!((r.shard, r.pass), (index, pass));
            parts.push((path.clone(), shard::read_part_header(&path).unwrap()));
        }
        parts
    };
    let parts0: Vec<(PathBuf, _)> = bake_pass(0, None);
    let passes = shard::merge(&atlas, &settings, &parts0, None).unwrap();
    let state_path = dir.path().join("pass0");
    shard::write_state(&state_path, &id, &passes).unwrap();
    let state = shard::read_state(&state_path, &atlas, false).unwrap();
    assert_eq!(state.header.done, 1);
    assert!(state.first.is_none(), "a shard does not read pass 0's results");
    let parts1 = bake_pass(1, Some((&state_path, &state)));
    let full = shard::read_state(&state_path, &atlas, true).unwrap();
    assert_eq!(full.id, state.id, "the id does not depend on which sections were read");
    let passes = shard::merge(&atlas, &settings, &parts1, Some((&state_path, full))).unwrap();
    let (got, merged) = shard::finish(&atlas, &settings, &resources, passes).unwrap();
    assert_eq!((merged.rays, merged.samples), (report.rays, report.samples));
    for (a, b) in want.iter().zip(&got) {
        let bits = |t: &[[f32; 3]]| t.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.texels), bits(&b.texels));
    }
}
