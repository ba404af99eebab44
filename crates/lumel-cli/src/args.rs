//! The command line's arguments: what each command takes and the bake options they share.

use clap::{Args, ValueEnum};
use std::path::PathBuf;

pub mod numbers;

/// Atlas and bake settings shared by every command that bakes. A sharded bake records them
/// in its part files (JSON, less threads and quiet) and merge bakes on with them.
#[derive(Args, Clone, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub struct BakeOptions {
    /// Lightmap layout: `charts` (charts packed by shape, bilinear) or `grid` (the paper's
    /// G.L: one cell per triangle, nearest).
    #[arg(long, default_value = "charts")]
    pub atlas: String,
    /// Lightmap UV (TEXCOORD_1): `generate` lays it out with --atlas; `from-file` keeps the
    /// file's own TEXCOORD_1 (e.g. Blender's Lightmap Pack) after checking it: every mesh needs
    /// one, with finite UVs in [0,1], no zero-area and no overlapping triangles (errors), and
    /// islands at least about 2 texels apart at the page size (a warning). Meshes of a material
    /// share a page unless their UVs overlap each other. A page keeps the size of the lightmap
    /// the file already has unless --texel-size is given; otherwise it follows the texel size
    /// and the ratio of 3D to UV area, clamped to --max-page-size.
    #[arg(long, value_enum, default_value_t = Uv2Source::Generate)]
    pub uv2: Uv2Source,
    /// With --uv2 from-file, when TEXCOORD_1 fails the check: `error` stops, naming the file, the
    /// meshes and the problems; `fallback` prints a warning and lays the scene out with --atlas.
    #[arg(long, value_enum, default_value_t = Uv2Invalid::Error)]
    pub uv2_invalid: Uv2Invalid,
    /// Charts and from-file: lightmap texels per metre. By default 50 (2 cm texels) for rooms
    /// and buildings, finer for a scene too small to get 65,536 texels that way, coarser for
    /// one that would get more than 1 Mi; from-file keeps the file's lightmap size. A glTF
    /// node, mesh or material with `extras.lumel_texel_size` keeps its own (charts).
    #[arg(long, conflicts_with = "texel_size", value_parser = numbers::texels_per_metre)]
    pub texels_per_metre: Option<f32>,
    /// Charts and from-file: metres per texel, the inverse of --texels-per-metre.
    #[arg(long, value_parser = numbers::texel_size)]
    pub texel_size: Option<f32>,
    /// Charts and from-file: largest page side in texels.
    #[arg(long, default_value_t = 2048, value_parser = numbers::page_size)]
    pub max_page_size: u32,
    /// Charts: most atlas pages allowed (the layout fails with a clear error beyond).
    #[arg(long, value_parser = numbers::at_least_one)]
    pub max_pages: Option<u32>,
    /// Grid: texels per side of each G.L page (a power of two); automatic by default.
    #[arg(long, value_parser = numbers::texels)]
    pub atlas_size: Option<u32>,
    /// Preferred cell size in texels when the page size is automatic.
    #[arg(long, default_value_t = 32, value_parser = numbers::texels)]
    pub cell_texels: u32,
    /// Bake threads (default: all cores).
    #[arg(long, value_parser = numbers::threads)]
    #[serde(skip)]
    pub threads: Option<usize>,
    /// Tile side in texels: the unit of work that threads and shards share out.
    #[arg(long, default_value_t = 64, value_parser = numbers::texels)]
    pub tile_size: u32,
    /// Most diffuse bounces after direct light (0: direct light only). The bake stops earlier,
    /// once a bounce adds less than 0.01 % of the indirect light: the default is every bounce.
    #[arg(long, default_value_t = 64)]
    pub bounces: u32,
    /// Points per texel where direct light is sampled (more where the estimate stays noisy,
    /// up to 4×); 1 samples the texel's centre only, the paper's bake.
    #[arg(long, default_value_t = 4, value_parser = numbers::samples)]
    pub samples: u32,
    /// Final-gather rays per texel (more where noisy, up to 4×): they bring every bounce.
    #[arg(long, default_value_t = 16, value_parser = numbers::samples)]
    pub indirect_samples: u32,
    /// Also bake ambient occlusion (the AO channel) with occluders up to this many metres.
    #[arg(long, value_parser = numbers::positive)]
    pub ao_distance: Option<f32>,
    /// Sky light, replacing the scene's: `none`, a constant radiance `R,G,B` in cd/m² (π·L lux
    /// on open ground), or an equirectangular `.hdr`/`.exr` map (top row up, +Y; centre column
    /// towards +X), importance-sampled.
    #[arg(long)]
    pub sky: Option<String>,
    /// What the lightmaps hold: `full`, all of the light; or `indirect`, mixed lighting: the
    /// direct light of the scene's point, spot and directional lights (those marked
    /// `extras.lumel_runtime: true` or `runtime = true` in a manifest, else all; at most four)
    /// is left to the runtime, which draws it from those lights, kept active in the output,
    /// shadowed by a baked shadowmask (a channel each); the lightmaps hold the rest, their
    /// bounces included.
    #[arg(long = "bake", value_enum, default_value_t = BakeMode::Full)]
    pub light: BakeMode,
    /// Multiplier of --sky.
    #[arg(long, default_value_t = 1.0, value_parser = numbers::non_negative)]
    pub sky_intensity: f32,
    /// Keep the Monte Carlo noise: no denoising of the baked pages.
    #[arg(long)]
    pub no_denoise: bool,
    /// Which filter denoises the pages: `builtin` (lumel's world-space filter) or `oidn`
    /// (Intel Open Image Denoise's lightmap filter; needs a lumel built with `--features oidn`).
    #[arg(long, value_enum, default_value_t = DenoiserChoice::Builtin)]
    pub denoiser: DenoiserChoice,
    /// Also bake a directional lightmap (dominant light direction and directionality per
    /// texel, for normal-mapped surfaces).
    #[arg(long)]
    pub directional: bool,
    /// Distance between irradiance probes (metres) in volumes that give none, and in the
    /// default volume over the scene (by default 1 m, and at least 4 probes along a scene's
    /// longest side); at most 2048 probes, spaced wider where that is more.
    #[arg(long, value_parser = numbers::positive)]
    pub probe_spacing: Option<f32>,
    /// No irradiance probes (they light what moves and what has no lightmap).
    #[arg(long)]
    pub no_probes: bool,
    /// The paper's bake: one point per texel, direct light from the scene's lights only (no
    /// emissive surfaces, bounces or denoising); overrides the sampling flags.
    #[arg(long)]
    pub paper_bake: bool,
    /// Light a lumel.toml scene as its `[[presets]]` entry of this name (default: the first).
    #[arg(long)]
    #[serde(default)]
    pub preset: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    #[serde(skip)]
    pub quiet: bool,
    /// What the scene's files may reach: the global `--allow-dir` and `--max-memory`.
    #[arg(skip)]
    #[serde(skip)]
    pub load: lumel_io::LoadOptions,
}

/// `--bake`: what the lightmaps hold.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BakeMode {
    Full,
    Indirect,
}

/// Where the lightmap UV comes from.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Uv2Source {
    Generate,
    FromFile,
}

/// `--denoiser`: the backend that denoises the baked pages.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DenoiserChoice {
    Builtin,
    Oidn,
}

/// What `--uv2 from-file` does with a TEXCOORD_1 that fails the check.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Uv2Invalid {
    Error,
    Fallback,
}

#[derive(Args)]
pub struct BakeArgs {
    /// A .gltf/.glb/.obj file, a built-in name (builtin:cornell, builtin:cloister) or a
    /// lumel.toml manifest (its [bake] keys stand in for flags not given).
    pub scene: String,
    /// Output .glb.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write each G.L page as EXR and as a tone-mapped PNG into this folder.
    #[arg(long)]
    pub dump_atlas: Option<PathBuf>,
    /// Write an HTML bake report into this folder: the pages as baked, their charts, a
    /// texel-density heat map, stage timings and the settings (see docs/report.md).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Print the bake report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub encoding: EncodingArgs,
    /// Checkpoint the bake into OUT.resume/ beside the output (each pass as 8 parts, the
    /// sharded bake's files) and continue from the parts already there, so a bake killed
    /// midway and run again with --resume loses at most the parts it was baking; the result
    /// has the bytes of an uninterrupted bake. The folder is removed when the bake is done.
    #[arg(long, conflicts_with_all = ["shard", "dump_atlas"])]
    pub resume: bool,
    #[command(flatten)]
    pub shard: ShardArgs,
    #[command(flatten)]
    pub bake: BakeOptions,
}

/// How the lightmap pages are written.
#[derive(Args, Clone, Copy)]
pub struct EncodingArgs {
    /// The HDR form of each lightmap page, besides the 8-bit sRGB PNG + intensity that every
    /// MOZ_lightmap viewer reads inside the .glb: `ktx2` (BC6H, Zstandard-supercompressed, beside
    /// the .glb: 1 byte a texel on the GPU), `exr` (exact f32, beside it), `exr-half` (f16, what
    /// the renderer holds), `rgbm` (an 8-bit RGBM PNG inside the .glb, LUMEL_lightmap_rgbm, for
    /// WebGL viewers) or `png` (nothing more). BENCHMARKS.md has each one's size and PSNR.
    #[arg(long, value_name = "ENCODING", default_value = "ktx2", value_parser = parse_encoding)]
    pub lightmap_encoding: lumel_io::gltf::export::LightmapEncoding,
    /// Write one mesh per draw batch (a material's meshes on one lightmap page, merged in
    /// world space: the paper's G.L batches) instead of the input's own nodes, names,
    /// transforms and instances.
    #[arg(long)]
    pub merge_batches: bool,
}

impl EncodingArgs {
    pub fn export(&self) -> lumel_io::gltf::export::ExportOptions {
        lumel_io::gltf::export::ExportOptions {
            lightmap_encoding: self.lightmap_encoding,
            merge_batches: self.merge_batches,
        }
    }
}

fn parse_encoding(s: &str) -> Result<lumel_io::gltf::export::LightmapEncoding, String> {
    use lumel_io::gltf::export::LightmapEncoding;
    LightmapEncoding::parse(s).ok_or_else(|| {
        let names: Vec<&str> = LightmapEncoding::ALL.iter().map(|e| e.name()).collect();
        format!("\"{s}\" is not one of {}", names.join(", "))
    })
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
    #[arg(long, default_value_t = 50.0, value_parser = numbers::fov)]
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
    /// Output image: .png (tone-mapped sRGB) or .exr (linear radiance in cd/m², RGB 32-bit
    /// float, before --exposure and the tone map; black where nothing is drawn).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Linear exposure multiplier (default: automatic from the lightmaps).
    #[arg(long, value_parser = numbers::positive)]
    pub exposure: Option<f32>,
    /// Show base colours only (no lightmap).
    #[arg(long)]
    pub unlit: bool,
    /// Darken the lightmap by the baked AO channel: E·(1 − s·(1 − AO)), s in [0, 1]; the
    /// scene needs one (`--ao-distance` when baking).
    #[arg(long, default_value_t = 0.0, value_parser = numbers::unit)]
    pub ao_strength: f32,
    /// Scene time in seconds: poses moving meshes and animated normal maps.
    #[arg(long, default_value_t = 0.0, value_parser = numbers::finite)]
    pub time: f32,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct ViewArgs {
    pub scene: String,
    #[arg(long, value_parser = numbers::positive)]
    pub exposure: Option<f32>,
    /// As `lumel render --ao-strength`.
    #[arg(long, default_value_t = 0.0, value_parser = numbers::unit)]
    pub ao_strength: f32,
    /// Window size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Quit by itself after this many frames (scripted runs).
    #[arg(long, value_parser = numbers::at_least_one)]
    pub frames: Option<u32>,
    /// With --frames: save the last frame here as PNG (rendered without the overlay).
    #[arg(long, requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// Start at the scene's camera N (0-based; C cycles them in the viewer).
    #[arg(long)]
    pub camera: Option<usize>,
    /// Hide the on-screen overlay (Tab toggles it).
    #[arg(long)]
    pub no_overlay: bool,
    #[command(flatten)]
    pub bake: BakeOptions,
}

#[derive(Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "lumel-demo")]
    pub out: PathBuf,
    /// Also write the paper's figures here (figures 11–20: see its index.md).
    #[arg(long)]
    pub gallery: Option<PathBuf>,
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

#[derive(Args)]
pub struct CompareArgs {
    /// The scene lumel renders (baked first when it has no lightmap), e.g. builtin:cornell.
    pub scene: String,
    /// The reference: linear radiance (cd/m², linear Rec.709) of the same view as an RGB
    /// OpenEXR, row 0 at the top; its size is the comparison's size.
    #[arg(long)]
    pub reference: PathBuf,
    #[command(flatten)]
    pub camera: CameraArgs,
    /// Linear exposure applied to both images before lumel's tone map (default: the
    /// reference's key, middle grey over its median luminance).
    #[arg(long, value_parser = numbers::positive)]
    pub exposure: Option<f32>,
    /// Render N×N samples per pixel (N times the size each way) and box-filter them down, as
    /// a path tracer's box pixel filter averages radiance over the pixel; 1 renders at size.
    /// Lowered when the device's largest texture is smaller.
    #[arg(long, default_value_t = 16, value_parser = numbers::supersample)]
    pub supersample: u32,
    /// Write lumel's render, tone-mapped, as PNG.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write the reference, tone-mapped the same way, as PNG.
    #[arg(long)]
    pub reference_png: Option<PathBuf>,
    /// Write |render − reference| of the tone-mapped images, ×4, as PNG.
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// Write lumel's linear render (after the box filter) as EXR.
    #[arg(long)]
    pub hdr_output: Option<PathBuf>,
    /// Print the figures as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Exit with an error when the PSNR is below this many dB.
    #[arg(long, value_parser = numbers::decibels)]
    pub min_psnr: Option<f64>,
    #[command(flatten)]
    pub bake: BakeOptions,
}

/// `lumel bake --shard`: one pass of a share of the tiles, for `lumel merge`.
#[derive(Args, Clone, Default)]
pub struct ShardArgs {
    /// Bake only shard I of N (0-based: `I/N`) of one pass and write a part file to -o, for
    /// `lumel merge`; `auto` takes I from the scheduler's environment (LUMEL_SHARD_INDEX,
    /// JOB_COMPLETION_INDEX of a Kubernetes Indexed Job, SLURM_ARRAY_TASK_ID minus
    /// SLURM_ARRAY_TASK_MIN, AWS_BATCH_JOB_ARRAY_INDEX) and N from --shard-count,
    /// LUMEL_SHARD_COUNT or SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
    /// With --shard auto: the number of shards.
    #[arg(long, requires = "shard", value_parser = numbers::at_least_one)]
    pub shard_count: Option<u32>,
    /// With --shard: the pass to bake, 0 (direct light) or 1 (the final gather, which holds
    /// every bounce; none with --bounces 0); by default 0, or the one after --previous's.
    #[arg(long, requires = "shard")]
    pub pass: Option<u32>,
    /// With --shard, pass 1: the merged state of pass 0 (`lumel merge` of its parts), whose
    /// pages the final gather reads.
    #[arg(long, requires = "shard")]
    pub previous: Option<PathBuf>,
}

/// `lumel merge`: the parts of one pass into the next pass's state or the output.
#[derive(Args)]
pub struct MergeArgs {
    /// The part files of one pass, every shard once.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// After the last pass: the output .glb (lightmaps beside it, as `lumel bake` writes
    /// them); before: the merged state file the next pass reads.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The merged state of the previous pass (passes ≥ 1; default: the one the parts name).
    #[arg(long)]
    pub previous: Option<PathBuf>,
    /// The scene, when it is not where the parts name it (its content must be the same).
    #[arg(long)]
    pub scene: Option<String>,
    /// After the last pass: also write each page as EXR and tone-mapped PNG into this folder.
    #[arg(long)]
    pub dump_atlas: Option<PathBuf>,
    /// Print the merge's report as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub encoding: crate::EncodingArgs,
    /// Threads for denoising and seams (default: all cores).
    #[arg(long, value_parser = numbers::threads)]
    pub threads: Option<usize>,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}
