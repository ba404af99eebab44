//! A hash grid over world positions: cubic cells of one size, points sorted by cell (Morton
//! order of the cell coordinates, then id) and an open-addressing table from a cell to its run.

use glam::Vec3;
use rayon::prelude::*;

/// Cell coordinates keep 21 bits per axis (the Morton key fills 63 bits).
const AXIS_CELLS: u32 = 1 << 21;
const EMPTY: u64 = u64::MAX;

pub struct HashGrid {
    lo: Vec3,
    inv_cell: f32,
    /// Point ids sorted by cell key, then id: the runs index into this order.
    pub order: Vec<u32>,
    /// Every non-empty cell in that order: its coordinates and its run.
    pub cells: Vec<Cell>,
    keys: Vec<u64>,
    runs: Vec<(u32, u32)>,
    mask: usize,
}

/// A cell's run of points and its box (a hair larger, for rounding).
#[derive(Clone, Copy, Debug)]
pub struct Run {
    pub start: usize,
    pub end: usize,
    pub lo: Vec3,
    pub hi: Vec3,
}

impl Run {
    /// Squared distance from `p` to the cell's box.
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        (self.lo - p).max(p - self.hi).max(Vec3::ZERO).length_squared()
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Cell {
    pub coords: [u32; 3],
    pub start: u32,
    pub end: u32,
}

impl HashGrid {
    /// Sorts `points` into cells of side `cell` (> 0). The order is unique (ties broken by id),
    /// so it is the same on any thread count.
    pub fn build(points: &[Vec3], cell: f32) -> Self {
        let lo = points.iter().fold(Vec3::splat(f32::INFINITY), |a, &p| a.min(p));
        let mut grid = HashGrid {
            lo,
            inv_cell: 1.0 / cell,
            order: Vec::new(),
            cells: Vec::new(),
            keys: Vec::new(),
            runs: Vec::new(),
            mask: 0,
        };
        let mut sorted: Vec<(u64, u32)> =
            points.par_iter().enumerate().map(|(i, &p)| (morton(grid.cell_of(p)), i as u32)).collect();
        sorted.par_sort_unstable();
        let cells = 1 + sorted.windows(2).filter(|w| w[0].0 != w[1].0).count();
        let size = (2 * cells).next_power_of_two();
        grid.keys = vec![EMPTY; size];
        grid.runs = vec![(0, 0); size];
        grid.mask = size - 1;
        let mut start = 0;
        for i in 1..=sorted.len() {
            if i == sorted.len() || sorted[i].0 != sorted[start].0 {
                let (key, run) = (sorted[start].0, (start as u32, i as u32));
                grid.insert(key, run);
                grid.cells.push(Cell { coords: unmorton(key), start: run.0, end: run.1 });
                start = i;
            }
        }
        grid.order = sorted.into_iter().map(|(_, id)| id).collect();
        grid
    }

    fn cell_of(&self, p: Vec3) -> [u32; 3] {
        let c = ((p - self.lo) * self.inv_cell).floor();
        c.to_array().map(|v| (v.max(0.0) as u32).min(AXIS_CELLS - 1))
    }

    /// The world box of cell `c`, 1% larger; the last cell of an axis (which holds everything
    /// beyond) reaches to infinity.
    fn cell_box(&self, c: [u32; 3]) -> (Vec3, Vec3) {
        let cell = 1.0 / self.inv_cell;
        let at = |v: u32| Vec3::from_array(c.map(|k| (k + v) as f32)) * cell + self.lo;
        let (lo, hi) = (at(0) - 0.01 * cell, at(1) + 0.01 * cell);
        let last = Vec3::from_array(c.map(|k| if k == AXIS_CELLS - 1 { f32::INFINITY } else { 0.0 }));
        (lo, hi.max(last))
    }

    fn slot(&self, key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & self.mask
    }

    fn insert(&mut self, key: u64, run: (u32, u32)) {
        let mut s = self.slot(key);
        while self.keys[s] != EMPTY {
            s = (s + 1) & self.mask;
        }
        self.keys[s] = key;
        self.runs[s] = run;
    }

    fn run(&self, key: u64) -> Option<(u32, u32)> {
        let mut s = self.slot(key);
        loop {
            match self.keys[s] {
                EMPTY => return None,
                k if k == key => return Some(self.runs[s]),
                _ => s = (s + 1) & self.mask,
            }
        }
    }

    /// How many cells on each side of a point's cell hold every point within `r` of it.
    pub fn reach(&self, r: f32) -> u32 {
        (r * self.inv_cell).ceil().max(1.0) as u32
    }

    /// Pushes onto `out` the run (range of [`HashGrid::order`]) of every non-empty cell within
    /// `reach` cells of `c` on each axis, in a fixed order (z, then y, then x).
    pub fn runs_near(&self, c: [u32; 3], reach: u32, out: &mut Vec<Run>) {
        let lo = c.map(|v| v.saturating_sub(reach));
        let hi = c.map(|v| (v + reach).min(AXIS_CELLS - 1));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    if let Some((s, e)) = self.run(morton([x, y, z])) {
                        let (lo, hi) = self.cell_box([x, y, z]);
                        out.push(Run { start: s as usize, end: e as usize, lo, hi });
                    }
                }
            }
        }
    }
}

/// Interleaves the low 21 bits of the three coordinates.
fn morton(c: [u32; 3]) -> u64 {
    let spread = |v: u32| {
        let mut x = (v & (AXIS_CELLS - 1)) as u64;
        x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
        x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
        x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
        x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
        (x | (x << 2)) & 0x1249_2492_4924_9249
    };
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// The three coordinates of a Morton key.
fn unmorton(key: u64) -> [u32; 3] {
    let compact = |mut x: u64| {
        x &= 0x1249_2492_4924_9249;
        x = (x | (x >> 2)) & 0x10c3_0c30_c30c_30c3;
        x = (x | (x >> 4)) & 0x100f_00f0_0f00_f00f;
        x = (x | (x >> 8)) & 0x001f_0000_ff00_00ff;
        x = (x | (x >> 16)) & 0x001f_0000_0000_ffff;
        ((x | (x >> 32)) & 0x1f_ffff) as u32
    };
    [compact(key), compact(key >> 1), compact(key >> 2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton([1, 0, 0]), 1);
        assert_eq!(morton([0, 1, 0]), 2);
        assert_eq!(morton([0, 0, 1]), 4);
        assert_eq!(morton([3, 0, 0]), 0b1001);
        assert_eq!(morton([AXIS_CELLS - 1; 3]), (1 << 63) - 1);
        for c in [[0, 0, 0], [1, 2, 3], [AXIS_CELLS - 1, 5, 77_777]] {
            assert_eq!(unmorton(morton(c)), c);
        }
    }

    #[test]
    fn runs_find_every_point_within_the_radius() {
        let points: Vec<Vec3> = (0..500)
            .map(|i| Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32) * 0.3)
            .collect();
        let grid = HashGrid::build(&points, 0.5);
        let (p, r) = (Vec3::new(1.0, 1.2, 0.6), 0.7);
        let (mut runs, mut found) = (Vec::new(), Vec::new());
        grid.runs_near(grid.cell_of(p), grid.reach(r), &mut runs);
        for run in runs.iter().filter(|run| run.distance_squared(p) < r * r) {
            found.extend(grid.order[run.start..run.end].iter().copied());
        }
        found.retain(|&i| points[i as usize].distance(p) < r);
        found.sort();
        let want: Vec<u32> = (0..500).filter(|&i| points[i as usize].distance(p) < r).collect();
        assert_eq!(found, want);
        assert!(want.len() > 10);
    }
}
