//! `lumel`: bake lightmaps and render pre-computed textures.

mod args;
mod bench;
mod commands;
mod gallery;
mod progress;
mod report;
mod resume;
mod shard;
mod steps;

pub use args::*;
use clap::parser::ValueSource;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "lumel",
    version,
    about = "Bake lightmaps (the paper's global lightmap) and render them in real time"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// A folder besides the scene's own that the scene's URIs (glTF buffers and images,
    /// lumel's extras, OBJ material libraries and maps, manifest textures) may reach; repeatable.
    #[arg(long, global = true, value_name = "DIR")]
    allow_dir: Vec<PathBuf>,
    /// Memory the scene loader may hold for one scene's data (files, decoded images, vertex
    /// arrays), in bytes or with K, M, G or T (powers of 1024); a file that declares more fails
    /// before it is allocated.
    #[arg(long, global = true, value_name = "BYTES", default_value = "4G")]
    max_memory: String,
}

#[derive(Subcommand)]
enum Command {
    /// Bake a scene's lightmaps and write a .glb with TEXCOORD_1 and MOZ_lightmap.
    Bake(BakeArgs),
    /// Render one view of a scene to a PNG (bakes first when the scene has no lightmap).
    Render(RenderArgs),
    /// Open a window on a scene with a fly camera.
    View(ViewArgs),
    /// Bake and render the built-in cloister into a folder.
    Demo(DemoArgs),
    /// Merge the part files of a sharded bake (`lumel bake --shard`): checks they are one whole
    /// set of one pass (same scene and settings, every shard once), then writes the merged state
    /// the next pass reads or, after the last pass, the .glb and lightmaps `lumel bake` writes.
    Merge(MergeArgs),
    /// Print a scene's triangles, batches, pages and texels.
    Info(InfoArgs),
    /// Render a scene's view in linear HDR and compare it with a reference render (EXR of
    /// linear radiance, e.g. Mitsuba's): PSNR of the tone-mapped images, RMSE of radiance.
    Compare(CompareArgs),
    /// Benchmarks: ray queries, bakes and chart layout.
    Bench {
        #[command(subcommand)]
        which: bench::BenchCommand,
    },
}

impl Command {
    /// The bake options of a command that takes them.
    fn bake_options(&mut self) -> Option<&mut BakeOptions> {
        match self {
            Command::Bake(a) => Some(&mut a.bake),
            Command::Render(a) => Some(&mut a.bake),
            Command::View(a) => Some(&mut a.bake),
            Command::Demo(a) => Some(&mut a.bake),
            Command::Info(a) => Some(&mut a.bake),
            Command::Compare(a) => Some(&mut a.bake),
            Command::Merge(_) | Command::Bench { .. } => None,
        }
    }
}

fn main() -> ExitCode {
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let load = match steps::load_options(&cli.allow_dir, &cli.max_memory) {
        Ok(load) => load,
        Err(e) => {
            eprintln!("error: {e:#}");
            return ExitCode::FAILURE;
        }
    };
    // A lumel.toml scene's [bake] settings stand in for the flags the command line left out.
    let given = |id: &str| {
        let sub = matches.subcommand().map(|(_, m)| m);
        sub.and_then(|m| m.value_source(id)).is_some_and(|s| s == ValueSource::CommandLine)
    };
    let mut command = cli.command;
    if let Some(opts) = command.bake_options() {
        opts.load = load.clone();
    }
    let result = match command {
        Command::Bake(mut a) => a.bake.apply_manifest(&a.scene, &given).and_then(|()| commands::bake(a)),
        Command::Render(mut a) => a.bake.apply_manifest(&a.scene, &given).and_then(|()| commands::render(a)),
        Command::View(mut a) => a.bake.apply_manifest(&a.scene, &given).and_then(|()| commands::view(a)),
        Command::Demo(a) => commands::demo(a),
        Command::Merge(a) => shard::merge(a, &load),
        Command::Info(mut a) => a.bake.apply_manifest(&a.scene, &given).and_then(|()| commands::info(a)),
        Command::Compare(mut a) => {
            a.bake.apply_manifest(&a.scene, &given).and_then(|()| commands::compare(a))
        }
        Command::Bench { which } => bench::run(which, &load),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
