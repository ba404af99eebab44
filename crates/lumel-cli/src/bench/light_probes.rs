//! `lumel bench light-probes`: what the irradiance probes cost. The bake: a scene's pages baked
//! once, then its probes alone at several spacings (seconds per thousand probes). The runtime:
//! the median frame with the moving meshes lit by the probes, as a ratio to the same frame
//! with probe lighting off, measured in one run.

use crate::steps;
use anyhow::{bail, Context, Result};
use lumel_bake::{BakeSettings, Baker, ProbeSettings};
use lumel_render::frame_timing::frame_times;
use lumel_render::{RenderOptions, Renderer};

/// The benchmark's settings.
pub struct LightProbeBench {
    pub scene: String,
    /// Camera name; the scene's first camera when it has none of that name.
    pub camera: String,
    pub spacings: Vec<f32>,
    pub frames: usize,
    pub size: (u32, u32),
}

pub fn run(b: &LightProbeBench, load: &lumel_io::LoadOptions) -> Result<()> {
    if b.frames == 0
        || b.size.0 == 0
        || b.size.1 == 0
        || b.spacings.iter().any(|s| !s.is_finite() || *s <= 0.0)
    {
        bail!("--frames, the size and every spacing must be positive");
    }
    let scene = steps::load(&b.scene, load)?;
    let settings = BakeSettings::default();
    let baked = Baker::new(settings.clone()).bake(&scene)?;
    let threads = rayon::current_num_threads();
    println!("{}: probes baked from its finished pages, {threads} threads", b.scene);
    println!("| spacing m | probes | moved | invalid | rays | wall s | s per 1000 probes |");
    println!("|---|---|---|---|---|---|---|");
    let still = baked.scene.meshes.len() - baked.atlas.moving.len();
    for &spacing in &b.spacings {
        let ps = ProbeSettings { spacing: Some(spacing), max_probes: usize::MAX, ..Default::default() };
        let (_, r) = lumel_bake::probes::bake_probes(
            &baked.scene,
            still,
            &ps,
            settings.relative_eps,
            settings.emissive_lights,
        );
        let per_k = r.seconds * 1000.0 / r.probes.max(1) as f64;
        println!(
            "| {spacing} | {} | {} | {} | {} | {:.2} | {per_k:.3} |",
            r.probes, r.moved, r.invalid, r.rays, r.seconds
        );
    }
    let cameras = &baked.scene.cameras;
    let camera = cameras.iter().find(|c| c.name == b.camera).or(cameras.first()).cloned();
    let camera = camera.context("the scene has no camera")?;
    let mut r = Renderer::new(&baked.scene)?;
    let mut median = |light_probes: bool| -> Result<f64> {
        let opts = RenderOptions { light_probes, ..Default::default() };
        let mut ms = frame_times(&mut r, &camera, b.size, &opts, 5, b.frames, |_, _| Ok(()))?;
        ms.sort_by(f64::total_cmp);
        Ok(ms[ms.len() / 2])
    };
    // Interleaved, three rounds each, the faster round kept: the machine's drift cancels.
    let (mut off, mut on) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        off = off.min(median(false)?);
        on = on.min(median(true)?);
    }
    println!();
    println!(
        "camera '{}', {}×{}, fastest of 3 interleaved medians of {} frames after 5 warm-up",
        camera.name, b.size.0, b.size.1, b.frames
    );
    println!("| probe lighting | median frame ms | ratio |");
    println!("|---|---|---|");
    println!("| off | {off:.2} | 1.00 |");
    println!("| on | {on:.2} | {:.2} |", on / off);
    Ok(())
}
