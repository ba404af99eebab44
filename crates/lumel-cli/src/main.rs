//! `lumel`: bake lightmaps and render pre-computed textures.

mod bench;
mod commands;
mod progress;

use clap::{Args, Parser, Subcommand};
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
    /// Print a scene's triangles, batches, pages and texels.
    Info(InfoArgs),
    /// Benchmarks: ray queries, bakes and chart layout.
    Bench {
        #[command(subcommand)]
        which: bench::BenchCommand,
    },
}

/// Atlas and bake settings shared by every command that bakes.
#[derive(Args, Clone)]
pub struct BakeOptions {
    /// Lightmap layout: `charts` (charts packed by shape, bilinear) or `grid` (the paper's
    /// G.L: one cell per triangle, nearest).
    #[arg(long, default_value = "charts")]
    pub atlas: String,
    /// Charts: world units (metres) per texel; automatic (about 1M texels) by default.
    #[arg(long)]
    pub texel_size: Option<f32>,
    /// Charts: largest page side in texels.
    #[arg(long, default_value_t = 2048)]
    pub max_page_size: u32,
    /// Grid: texels per side of each G.L page (a power of two); automatic by default.
    #[arg(long)]
    pub atlas_size: Option<u32>,
    /// Preferred cell size in texels when the page size is automatic.
    #[arg(long, default_value_t = 32)]
    pub cell_texels: u32,
    /// Bake threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Args)]
pub struct BakeArgs {
    /// A .gltf/.glb/.obj file or a built-in name (builtin:cornell, builtin:cloister).
    pub scene: String,
    /// Output .glb.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write each G.L page as EXR and as a tone-mapped PNG into this folder.
    #[arg(long)]
    pub dump_atlas: Option<PathBuf>,
    /// Print the bake report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct CameraArgs {
    /// Index of a camera of the scene.
    #[arg(long, conflicts_with_all = ["look_from", "look_at"])]
    pub camera: Option<usize>,
    /// Eye position x,y,z (with --look-at).
    #[arg(long, requires = "look_at", allow_hyphen_values = true)]
    pub look_from: Option<String>,
    /// Target x,y,z (with --look-from).
    #[arg(long, requires = "look_from", allow_hyphen_values = true)]
    pub look_at: Option<String>,
    /// Vertical field of view in degrees for --look-from.
    #[arg(long, default_value_t = 50.0)]
    pub fov: f32,
}

#[derive(Args)]
pub struct RenderArgs {
    pub scene: String,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Linear exposure multiplier (default: automatic from the lightmaps).
    #[arg(long)]
    pub exposure: Option<f32>,
    /// Show base colours only (no lightmap).
    #[arg(long)]
    pub unlit: bool,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct ViewArgs {
    pub scene: String,
    #[arg(long)]
    pub exposure: Option<f32>,
    /// Window size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Quit by itself after this many frames (scripted runs).
    #[arg(long)]
    pub frames: Option<u32>,
    /// With --frames: save the last frame here as PNG.
    #[arg(long, requires = "frames")]
    pub screenshot: Option<PathBuf>,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "lumel-demo")]
    pub out: PathBuf,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct InfoArgs {
    pub scene: String,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub bake: BakeOptions,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bake(a) => commands::bake(a),
        Command::Render(a) => commands::render(a),
        Command::View(a) => commands::view(a),
        Command::Demo(a) => commands::demo(a),
        Command::Info(a) => commands::info(a),
        Command::Bench { which } => bench::run(which),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
