//! Tiles dealt to shards by estimated cost.

use crate::tiles::{tiles, Tile};
use lumel_atlas::Atlas;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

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
