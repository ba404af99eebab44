//! `lumel bench`: ray-query throughput on the shared workload, bake throughput, and chart
//! layout (utilisation and wall time, with exports for the xatlas comparison), probe frame cost.

mod atlas;
mod billboards;
mod encodings;
mod light_probes;
mod probes;

use crate::commands;
use crate::steps;
use anyhow::{Context, Result};
use clap::Subcommand;
use lumel_bake::bench as rays;
use lumel_io::LoadOptions;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Closest-hit and occlusion throughput on a mesh and a ray file (f32×7 per ray).
    Rays {
        #[arg(long)]
        mesh: PathBuf,
        #[arg(long)]
        rays: PathBuf,
        #[arg(long, default_value_t = 2)]
        threads: usize,
    },
    /// Bake wall time and texels/s of the built-in scenes.
    Bake {
        #[arg(long)]
        threads: Option<usize>,
        /// Scenes to bake (default: the built-in ones).
        scenes: Vec<String>,
    },
    /// Chart layout of scenes merged into one object (the triangles `--export-obj` writes):
    /// charts, pages, page texels, covered texels, utilisation, layout wall and CPU time.
    Atlas(atlas::AtlasBench),
    /// Frame cost of one reflection probe (static, dynamic at 128² and 256², time-sliced,
    /// on change) as a ratio to the frame without it, in one run.
    Probes {
        /// Scene (builtin:NAME or a file) with a camera.
        #[arg(long, default_value = "builtin:cornell")]
        scene: String,
        /// Mesh that becomes the probe's mirror (excluded from its capture).
        #[arg(long, default_value = "short_block")]
        object: String,
        #[arg(long, default_value_t = 60)]
        frames: usize,
        #[arg(long, default_value_t = 640)]
        width: u32,
        #[arg(long, default_value_t = 480)]
        height: u32,
    },
    /// Irradiance probes: bake seconds per thousand probes at several spacings, and the frame
    /// with probe lighting as a ratio to the frame without, in one run.
    LightProbes {
        /// Scene (builtin:NAME or a file) with a camera and something without a page.
        #[arg(long, default_value = "builtin:cloister")]
        scene: String,
        /// Camera to time (the scene's first when it has none of that name).
        #[arg(long, default_value = "fountain")]
        camera: String,
        /// Probe spacings to bake, metres (comma-separated).
        #[arg(long, value_delimiter = ',', default_value = "2,1,0.5")]
        spacings: Vec<f32>,
        #[arg(long, default_value_t = 60)]
        frames: usize,
        #[arg(long, default_value_t = 640)]
        width: u32,
        #[arg(long, default_value_t = 480)]
        height: u32,
    },
    /// Size and PSNR of every lightmap encoding (f32 and f16 EXR, sRGB PNG + intensity, RGBM and
    /// RGBD PNG, BC6H KTX2 with and without Zstandard) against the f16 pages the renderer holds.
    Encodings {
        /// Scene (builtin:NAME or a file); baked first unless lumel baked it already.
        #[arg(default_value = "builtin:cloister")]
        scene: String,
        /// The table as JSON.
        #[arg(long)]
        json: bool,
        /// Size of the camera views rendered from each encoding (WxH).
        #[arg(long, default_value = "480x270")]
        view_size: String,
        /// Do not render the views (no GPU adapter needed).
        #[arg(long)]
        no_views: bool,
        #[command(flatten)]
        bake: crate::BakeOptions,
    },
    /// Frame time against billboard count (alpha-blended smoke, sorted every frame) as a
    /// ratio to the frame without billboards, in one run.
    Billboards {
        #[arg(long, default_value = "builtin:cornell")]
        scene: String,
        /// Instance counts to time.
        #[arg(long, value_delimiter = ',', default_values_t = [1000, 10000, 100000])]
        counts: Vec<usize>,
        #[arg(long, default_value_t = 30)]
        frames: usize,
        #[arg(long, default_value_t = 640)]
        width: u32,
        #[arg(long, default_value_t = 480)]
        height: u32,
    },
}

pub fn run(which: BenchCommand, load: &LoadOptions) -> Result<()> {
    match which {
        BenchCommand::Encodings { scene, json, view_size, no_views, bake } => {
            let view = if no_views { None } else { Some(commands::parse_size(&view_size)?) };
            encodings::run(&scene, &crate::BakeOptions { load: load.clone(), ..bake }, view, json)
        }
        BenchCommand::Billboards { scene, counts, frames, width, height } => {
            billboards::run(&scene, load, &counts, frames, (width, height))
        }
        BenchCommand::Probes { scene, object, frames, width, height } => {
            probes::run(&probes::ProbeBench { scene, object, frames, width, height }, load)
        }
        BenchCommand::LightProbes { scene, camera, spacings, frames, width, height } => {
            let b = light_probes::LightProbeBench { scene, camera, spacings, frames, size: (width, height) };
            light_probes::run(&b, load)
        }
        BenchCommand::Rays { mesh, rays, threads } => ray_throughput(&mesh, &rays, threads),
        BenchCommand::Bake { threads, scenes } => bake_throughput(scenes, threads, load),
        BenchCommand::Atlas(b) => atlas::run(b, load),
    }
}

/// Closest-hit and occlusion throughput of `mesh` (OBJ) against `ray_file`.
fn ray_throughput(mesh: &Path, ray_file: &Path, threads: usize) -> Result<()> {
    let t0 = Instant::now();
    let tris = rays::read_obj_triangles(mesh).with_context(|| format!("{}", mesh.display()))?;
    let ray_list = rays::read_rays(ray_file).with_context(|| format!("{}", ray_file.display()))?;
    let load_s = t0.elapsed().as_secs_f64();
    let (bvh, build_s) = rays::build_bvh(&tris, threads);
    println!(
        "lumel: triangles={} rays={} threads={threads} load_s={load_s:.3} build_s={build_s:.3}",
        tris.len(),
        ray_list.len()
    );
    println!("{}", rays::bench_rays(&bvh, &ray_list, threads));
    Ok(())
}

/// Bake wall time and texels per second of `scenes` (default: the built-in ones), baked as
/// the paper bakes: one point per texel, direct light, on a grid.
fn bake_throughput(scenes: Vec<String>, threads: Option<usize>, load: &LoadOptions) -> Result<()> {
    let scenes = if scenes.is_empty() {
        lumel_builtin::NAMES.iter().map(|n| format!("builtin:{n}")).collect()
    } else {
        scenes
    };
    let opts = crate::BakeOptions {
        atlas: "grid".into(),
        uv2: crate::Uv2Source::Generate,
        uv2_invalid: crate::Uv2Invalid::Error,
        texel_size: None,
        texels_per_metre: None,
        max_page_size: 2048,
        max_pages: None,
        atlas_size: None,
        cell_texels: 32,
        threads,
        tile_size: 64,
        // The paper's bake: one point per texel, direct light.
        bounces: 0,
        samples: 1,
        indirect_samples: 8,
        ao_distance: None,
        sky: None,
        sky_intensity: 1.0,
        light: crate::args::BakeMode::Full,
        no_denoise: true,
        denoiser: crate::DenoiserChoice::Builtin,
        directional: false,
        probe_spacing: None,
        no_probes: true,
        paper_bake: false,
        preset: None,
        quiet: true,
        load: load.clone(),
    };
    println!(
        "{:<20} {:>10} {:>12} {:>12} {:>9} {:>12}",
        "scene", "triangles", "texels", "rays", "wall_s", "texels/s"
    );
    for spec in scenes {
        let scene = steps::load(&spec, load)?;
        let (_, r) = steps::bake_scene(&scene, &opts)?;
        println!(
            "{:<20} {:>10} {:>12} {:>12} {:>9.3} {:>12.0}",
            spec,
            r.triangles,
            r.baked_texels,
            r.rays,
            r.seconds,
            r.baked_texels as f64 / r.seconds
        );
    }
    Ok(())
}
