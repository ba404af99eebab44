//! `lumel bench`: ray-query throughput on the shared workload, and bake throughput.

use crate::commands;
use anyhow::{Context, Result};
use clap::Subcommand;
use lumel_bake::bench as rays;
use std::path::PathBuf;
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
}

pub fn run(which: BenchCommand) -> Result<()> {
    match which {
        BenchCommand::Rays { mesh, rays: ray_file, threads } => {
            let t0 = Instant::now();
            let tris = rays::read_obj_triangles(&mesh).with_context(|| format!("{}", mesh.display()))?;
            let ray_list = rays::read_rays(&ray_file).with_context(|| format!("{}", ray_file.display()))?;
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
        BenchCommand::Bake { threads, scenes } => {
            let scenes = if scenes.is_empty() {
                lumel_scene::builtin::NAMES.iter().map(|n| format!("builtin:{n}")).collect()
            } else {
                scenes
            };
            let opts = crate::BakeOptions {
                atlas: "grid".into(),
                uv2: crate::Uv2Source::Generate,
                uv2_invalid: crate::Uv2Invalid::Error,
                texel_size: None,
                max_page_size: 2048,
                max_pages: None,
                atlas_size: None,
                cell_texels: 32,
                threads,
                // The paper's bake: one point per texel, direct light.
                bounces: 0,
                samples: 1,
                indirect_samples: 8,
                ao_distance: None,
                no_denoise: true,
                quiet: true,
            };
            println!(
                "{:<20} {:>10} {:>12} {:>12} {:>9} {:>12}",
                "scene", "triangles", "texels", "rays", "wall_s", "texels/s"
            );
            for spec in scenes {
                let scene = commands::load(&spec)?;
                let (_, r) = commands::bake_scene(&scene, &opts)?;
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
    }
}
