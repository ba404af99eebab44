//! `lumel bench billboards`: frame time against billboard count (smoke puffs, alpha-blended and
//! sorted back to front every frame, soft edges) over the Cornell box, against the same frame
//! without billboards, in one run.

use crate::steps;
use anyhow::{bail, Context, Result};
use glam::{Vec2, Vec3};
use lumel_builtin::flipbooks::{smoke, SMOKE_GRID};
use lumel_render::frame_timing::frame_times;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{BillboardInstance, BillboardSet, Scene};

fn with_puffs(base: &Scene, n: usize) -> Scene {
    let mut s = base.clone();
    if n == 0 {
        return s;
    }
    s.textures.push(smoke(64));
    let (lo, hi) = base.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE));
    let size = (hi - lo).length() * 0.04;
    // A deterministic scatter through the middle of the scene's box.
    let r = |k: usize, c: i32| lumel_builtin::procedural::rand(k as i32, c, 3);
    let instances = (0..n)
        .map(|k| BillboardInstance {
            position: lo
                + (hi - lo) * Vec3::new(0.2 + 0.6 * r(k, 0), 0.2 + 0.6 * r(k, 1), 0.2 + 0.6 * r(k, 2)),
            size: Vec2::splat(size),
            rotation: std::f32::consts::TAU * r(k, 3),
            start: 5.0 * r(k, 4),
            light: None,
        })
        .collect();
    s.billboards.push(BillboardSet {
        name: "bench smoke".into(),
        sheet: s.textures.len() - 1,
        cols: SMOKE_GRID.0,
        rows: SMOKE_GRID.1,
        frames: SMOKE_GRID.0 * SMOKE_GRID.1,
        fps: 12.0,
        blend_frames: true,
        soft_distance: size * 0.5,
        instances,
        ..Default::default()
    });
    s
}

pub fn run(
    scene: &str,
    load: &lumel_io::LoadOptions,
    counts: &[usize],
    frames: usize,
    (width, height): (u32, u32),
) -> Result<()> {
    if frames == 0 || width == 0 || height == 0 {
        bail!("--frames, --width and --height must be at least 1");
    }
    let base = steps::load(scene, load)?;
    let camera = base.cameras.first().cloned().context("the scene has no camera")?;
    println!("{scene}, {width}×{height}, median of {frames} frames after 5 warm-up");
    println!("| billboards | median frame ms | ratio | draw calls |");
    println!("|---|---|---|---|");
    let mut none = None;
    for &n in std::iter::once(&0).chain(counts) {
        let s = with_puffs(&base, n);
        let mut r = Renderer::new(&s)?;
        let opts = RenderOptions { time: 1.0, ..Default::default() };
        let mut ms = frame_times(&mut r, &camera, (width, height), &opts, 5, frames, |_, _| Ok(()))?;
        // One more frame for its statistics.
        let draws = r.render_image(&camera, 8, 8, &opts)?.1.draw_calls;
        ms.sort_by(f64::total_cmp);
        let median = ms[ms.len() / 2];
        let base_ms = *none.get_or_insert(median);
        println!("| {n} | {median:.2} | {:.2} | {draws} |", median / base_ms);
    }
    Ok(())
}
