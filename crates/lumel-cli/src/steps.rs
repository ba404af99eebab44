//! The steps the commands share: the options a scene file sets, loading, laying out, baking,
//! checking outputs, and the command line's words for the libraries' errors.

use crate::progress::BakeProgress;
use crate::{BakeOptions, DenoiserChoice, Uv2Invalid, Uv2Source};
use anyhow::{bail, Context, Result};
use lumel_atlas::{Atlas, AtlasSettings, ChartSettings, FromFileSettings, GridSettings, OnInvalid};
use lumel_bake::{
    AoSettings, BakeError, BakeReport, BakeSettings, Baked, Baker, Denoiser, ProbeSettings, Resources,
    Samples,
};
use lumel_io::{codec::hdr, fs::atomic, LoadOptions};
use lumel_scene::Scene;
use std::path::{Path, PathBuf};

impl BakeOptions {
    /// When `scene` is a lumel.toml, takes its `[bake]` keys for the options whose flag
    /// `given(id)` says the command line did not set.
    pub fn apply_manifest(&mut self, scene: &str, given: &dyn Fn(&str) -> bool) -> Result<()> {
        if !scene.to_ascii_lowercase().ends_with(".toml") {
            return Ok(());
        }
        let b = lumel_io::manifest::read_manifest_with(scene.as_ref(), &self.load).map_err(load_error)?.bake;
        let unset = |id: &str| !given(id);
        let density_unset = unset("texel_size") && unset("texels_per_metre");
        if let Some(v) = b.texel_size.filter(|_| density_unset) {
            self.texel_size = Some(v);
        }
        if let Some(v) = b.texels_per_metre.filter(|_| density_unset) {
            self.texels_per_metre = Some(v);
        }
        if let Some(v) = b.ao_distance.filter(|_| unset("ao_distance")) {
            self.ao_distance = Some(v);
        }
        for (value, field, id) in [
            (b.bounces, &mut self.bounces, "bounces"),
            (b.samples, &mut self.samples, "samples"),
            (b.indirect_samples, &mut self.indirect_samples, "indirect_samples"),
            (b.max_page_size, &mut self.max_page_size, "max_page_size"),
        ] {
            if let Some(v) = value.filter(|_| unset(id)) {
                *field = v;
            }
        }
        if let Some(d) = b.denoise.filter(|_| unset("no_denoise")) {
            self.no_denoise = !d;
        }
        if let Some(d) = b.denoiser.filter(|_| unset("denoiser")) {
            self.denoiser = if d == "oidn" { DenoiserChoice::Oidn } else { DenoiserChoice::Builtin };
        }
        if let Some(a) = b.atlas.filter(|_| unset("atlas")) {
            self.atlas = a.name().to_string();
        }
        Ok(())
    }

    pub fn atlas_settings(&self) -> Result<AtlasSettings> {
        let generated = self.generated_settings()?;
        if self.uv2 == Uv2Source::Generate {
            return Ok(generated);
        }
        self.check_texel_options()?;
        Ok(AtlasSettings::FromFile(FromFileSettings {
            texel_size: self.texel_size(),
            max_page_size: self.max_page_size,
            on_invalid: match self.uv2_invalid {
                Uv2Invalid::Error => OnInvalid::Error,
                Uv2Invalid::Fallback => OnInvalid::Fallback(Box::new(generated)),
            },
            ..Default::default()
        }))
    }

    /// The layout `--atlas` names.
    fn generated_settings(&self) -> Result<AtlasSettings> {
        match self.atlas.as_str() {
            "grid" => Ok(AtlasSettings::Grid(GridSettings {
                atlas_size: self.atlas_size,
                cell_texels: self.cell_texels,
                ..Default::default()
            })),
            "charts" => {
                self.check_texel_options()?;
                Ok(AtlasSettings::Charts(ChartSettings {
                    texel_size: self.texel_size(),
                    max_page_size: self.max_page_size,
                    max_pages: self.max_pages,
                    ..Default::default()
                }))
            }
            other => bail!("unknown atlas mode '{other}' (available: charts, grid)"),
        }
    }

    /// The texel size asked for, by `--texel-size` or `--texels-per-metre`.
    fn texel_size(&self) -> Option<f32> {
        self.texel_size.or(self.texels_per_metre.map(|d| 1.0 / d))
    }

    fn check_texel_options(&self) -> Result<()> {
        if let Some(t) = self.texel_size.filter(|t| !(t.is_finite() && *t > 0.0)) {
            bail!("--texel-size {t}: expected a positive number of metres per texel");
        }
        if let Some(d) =
            self.texels_per_metre.filter(|d| !(d.is_finite() && *d > 0.0 && (1.0 / d).is_finite()))
        {
            bail!("--texels-per-metre {d}: expected a positive number of texels per metre");
        }
        if self.texel_size.is_some() && self.texels_per_metre.is_some() {
            bail!("texel_size and texels_per_metre both set: give one");
        }
        if self.max_page_size < 16 {
            bail!("--max-page-size {}: expected at least 16 texels", self.max_page_size);
        }
        Ok(())
    }

    pub fn bake_settings(&self) -> Result<BakeSettings> {
        if self.tile_size == 0 {
            bail!("--tile-size 0: expected at least 1 texel");
        }
        let tile_size = self.tile_size;
        if self.paper_bake {
            let directional = self.directional;
            return Ok(BakeSettings { directional, tile_size, ..BakeSettings::direct_only() });
        }
        let d = BakeSettings::default();
        if self.samples == 0 || self.indirect_samples == 0 {
            bail!("--samples and --indirect-samples must be at least 1");
        }
        if let Some(a) = self.ao_distance.filter(|a| !(a.is_finite() && *a > 0.0)) {
            bail!("--ao-distance {a}: expected a positive number of metres");
        }
        if let Some(s) = self.probe_spacing.filter(|s| !(s.is_finite() && *s > 0.0)) {
            bail!("--probe-spacing {s}: expected a positive number of metres");
        }
        let probes =
            (!self.no_probes).then(|| ProbeSettings { spacing: self.probe_spacing, ..Default::default() });
        let samples = |n: u32, s: Samples| Samples { min: n, max: if n == 1 { 1 } else { 4 * n }, ..s };
        let settings = BakeSettings {
            bounces: self.bounces,
            direct_samples: samples(self.samples, d.direct_samples),
            indirect_samples: samples(self.indirect_samples, d.indirect_samples),
            ao: self.ao_distance.map(|distance| AoSettings { distance, ..Default::default() }),
            denoise: if self.no_denoise { None } else { d.denoise.clone() },
            denoiser: match self.denoiser {
                DenoiserChoice::Builtin => Denoiser::Builtin,
                DenoiserChoice::Oidn => Denoiser::Oidn,
            },
            directional: self.directional,
            tile_size,
            probes,
            ..d
        };
        // Before the scene is loaded: can the denoiser run in this build, on this machine?
        settings.check_denoiser().with_context(|| format!("--denoiser {}", settings.denoiser))?;
        Ok(settings)
    }

    /// What the bake may use: `--threads`, and `--max-memory` for the whole process.
    pub fn resources(&self) -> Resources {
        Resources { threads: self.threads, max_memory: Some(self.load.max_memory), held_bytes: 0 }
    }

    /// The [`Baker`] these options describe, reporting progress to `progress`.
    pub fn baker<'p>(&self, progress: &'p (dyn Fn(u64, u64) + Sync)) -> Result<Baker<'p>> {
        let baker = Baker::new(self.bake_settings()?).with_atlas(self.atlas_settings()?);
        Ok(baker.with_resources(self.resources()).with_progress(progress))
    }
}

/// What scene files may reach, from `--allow-dir` and `--max-memory`.
pub fn load_options(allow_dirs: &[PathBuf], max_memory: &str) -> Result<LoadOptions> {
    let max_memory = lumel_io::parse_size(max_memory).map_err(|e| anyhow::anyhow!("--max-memory {e}"))?;
    if let Some(d) = allow_dirs.iter().find(|d| !d.is_dir()) {
        bail!("--allow-dir {}: no such folder", d.display());
    }
    Ok(LoadOptions { allow_dirs: allow_dirs.to_vec(), max_memory })
}

/// A load error in the command line's words: the [`LoadOptions`] fields it names become the
/// flags that set them.
pub(crate) fn load_error(e: lumel_io::Error) -> anyhow::Error {
    let text = e.to_string();
    if !text.contains("LoadOptions::") {
        return e.into();
    }
    anyhow::anyhow!(text
        .replace("LoadOptions::max_memory", "--max-memory")
        .replace("LoadOptions::allow_dirs", "--allow-dir"))
}

/// A layout error in the command line's words: each remedy names the flags that apply it.
pub(crate) fn atlas_error(e: lumel_atlas::AtlasError) -> anyhow::Error {
    use lumel_atlas::AtlasError as E;
    match e {
        E::GridTooFine { material, triangles, k, max, cell, min } => anyhow::anyhow!(
            "batch '{material}': {triangles} triangles need a {k}×{k} grid; at most {max} texels per side \
             gives cells of {cell} texels (< {min}); raise --atlas-size or use --atlas charts"
        ),
        E::TooManyTexels { texels, max, texel_size } => anyhow::anyhow!(
            "texel size {texel_size} m needs about {texels} texels of surface, more than {max}; raise --texel-size"
        ),
        E::TooManyPages { pages, max } => anyhow::anyhow!(
            "the layout needs {pages} pages, more than the {max} allowed; raise --max-pages, --max-page-size \
             or --texel-size"
        ),
        E::ChartTooLarge { need, max, place } => anyhow::anyhow!(
            "{place} needs {need} texels but pages are at most {max}; give it a larger texel size \
             (extras.lumel_texel_size, or --texel-size) or larger pages (--max-page-size)"
        ),
        E::InvalidUv2(r) => anyhow::anyhow!(
            "{}: TEXCOORD_1 cannot be used as the lightmap UV (--uv2 from-file): {}; fix the UVs (e.g. \
             Blender's Lightmap Pack), or pass --uv2-invalid fallback or --uv2 generate",
            r.source,
            r.errors_text()
        ),
        e => e.into(),
    }
}

/// Loads a scene file or built-in scene.
pub fn load(spec: &str, load: &LoadOptions) -> Result<Scene> {
    lumel_io::load_with(spec, load).map_err(load_error).inspect(|s| warn_oddities(spec, s, false))
}

/// Loads a scene as a bake lights it: a manifest as its `--preset` (default: its first).
pub fn load_lit(spec: &str, opts: &BakeOptions) -> Result<Scene> {
    let scene = lumel_io::load_preset(spec, &opts.load, opts.preset.as_deref()).map_err(load_error)?;
    warn_oddities(spec, &scene, opts.sky.as_deref().is_some_and(|s| s != "none"));
    Ok(scene)
}

/// Prints a warning for each legal but odd value of the scene `spec` names; `sky_given`: a
/// `--sky` will light it.
fn warn_oddities(spec: &str, scene: &Scene, sky_given: bool) {
    use lumel_scene::lint::{oddities, Oddity};
    for odd in oddities(scene).into_iter().filter(|o| !(sky_given && *o == Oddity::NoLight)) {
        eprintln!("warning: {spec}: {odd}");
    }
}

/// Error `e` of work on the scene `spec` names it first, as load errors do.
pub fn in_scene(spec: &str) -> impl Fn(anyhow::Error) -> anyhow::Error + '_ {
    move |e| anyhow::anyhow!("{spec}: {e:#}")
}

/// Lays out the lightmap UVs; prints what the check of a file's TEXCOORD_1 warns about.
pub fn layout(scene: &Scene, opts: &BakeOptions) -> Result<Atlas> {
    let atlas = lumel_atlas::layout(scene, &opts.atlas_settings()?).map_err(atlas_error)?;
    for w in atlas.uv2.iter().flat_map(|r| r.warning_lines()) {
        eprintln!("warning: {w}");
    }
    Ok(atlas)
}

/// Lays out and bakes a scene with a progress bar.
pub fn bake_scene(scene: &Scene, opts: &BakeOptions) -> Result<(Scene, BakeReport)> {
    let b = bake_atlas(scene, opts)?;
    Ok((b.scene, b.report))
}

/// [`bake_scene`], keeping the atlas and the layout's wall time. `--sky` replaces the
/// scene's sky first.
pub fn bake_atlas(scene: &Scene, opts: &BakeOptions) -> Result<Baked> {
    let mut prepared = scene.clone();
    if let Some(spec) = &opts.sky {
        prepared.sky = lumel_io::parse_sky(spec, opts.sky_intensity).map_err(load_error).context("--sky")?;
    }
    choose_runtime_lights(&mut prepared, opts)?;
    let scene = &prepared;
    let t = std::time::Instant::now();
    let atlas = layout(scene, opts)?;
    let layout_seconds = t.elapsed().as_secs_f64();
    let progress = BakeProgress::new(opts.quiet);
    let tick = |done, total| progress.update(done, total);
    // One budget bounds the process: the bake gets `--max-memory` less the scene loaded.
    let resources = Resources { held_bytes: lumel_bake::memory::scene_bytes(scene), ..opts.resources() };
    let result = opts.baker(&tick)?.with_resources(resources).bake_atlas(atlas);
    progress.finish();
    Ok(Baked { layout_seconds, ..result.map_err(flag_error)? })
}

/// `--bake`: marks the lights whose direct light the runtime draws (`indirect`), or none.
pub fn choose_runtime_lights(scene: &mut Scene, opts: &BakeOptions) -> Result<()> {
    match opts.light {
        crate::args::BakeMode::Full => scene.lights.iter_mut().for_each(|l| l.runtime = None),
        crate::args::BakeMode::Indirect => {
            lumel_bake::mixed::runtime_lights(scene).context("--bake indirect")?;
        }
    }
    Ok(())
}

/// A bake's error as the command line says it: the memory budget is `--max-memory`.
pub fn flag_error(e: BakeError) -> anyhow::Error {
    match e {
        BakeError::Memory(m) => {
            let text = m.to_string();
            let text = text.trim_start_matches("memory budget ");
            let text = text.replace("; raise the budget or use a larger texel size", "");
            anyhow::anyhow!("--max-memory {text}; raise --max-memory or use a larger --texel-size")
        }
        other => other.into(),
    }
}

fn is_baked(scene: &Scene) -> bool {
    scene.materials.iter().any(|m| m.lightmap.is_some()) && !scene.lightmaps.is_empty()
}

/// The names of a manifest's lighting presets (none for other scenes).
pub fn preset_names(spec: &str, load: &LoadOptions) -> Result<Vec<String>> {
    if !spec.to_ascii_lowercase().ends_with(".toml") {
        return Ok(Vec::new());
    }
    let m = lumel_io::manifest::read_manifest_with(spec.as_ref(), load).map_err(load_error)?;
    Ok(m.presets.into_iter().map(|p| p.name).collect())
}

/// The scene with lightmaps: as loaded when it already has them (and no preset relights
/// it), else baked now.
pub(crate) fn baked(spec: &str, opts: &BakeOptions) -> Result<Scene> {
    let scene = load_lit(spec, opts)?;
    if is_baked(&scene) && preset_names(spec, &opts.load)?.is_empty() {
        return Ok(scene);
    }
    Ok(bake_scene(&scene, opts)?.0)
}

/// Refuses an output whose folder does not exist, before any work is done.
pub fn check_output(path: &Path) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        bail!("{}: output folder does not exist", dir.display());
    }
    Ok(())
}

/// As [`check_output`], and fails unless `path`'s extension is one of `exts` (lower case, no
/// dot): lumel writes a file in the format its name says, `what` saying which that is.
pub fn check_output_file(path: &Path, exts: &[&str], what: &str) -> Result<()> {
    check_output(path)?;
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref().is_some_and(|e| exts.contains(&e)) {
        return Ok(());
    }
    let names: Vec<String> = exts.iter().map(|e| format!(".{e}")).collect();
    bail!("{}: expected a {} file name ({what})", path.display(), names.join(" or "))
}

/// [`check_output_file`] for what `lumel bake -o` writes.
pub fn check_glb_output(path: &Path) -> Result<()> {
    check_output_file(path, &["glb"], "lumel writes binary glTF")
}

/// Writes each page as EXR (exact HDR) and as a tone-mapped PNG preview.
pub fn dump_atlas(scene: &Scene, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    let mut files = Vec::new();
    for (i, page) in scene.lightmaps.iter().enumerate() {
        let exr = dir.join(format!("atlas-{i}.exr"));
        hdr::write_exr(&exr, page)?;
        let png = dir.join(format!("atlas-{i}.png"));
        atomic::write(&png, &hdr::tonemap_png(page))
            .with_context(|| format!("{}: cannot write", png.display()))?;
        files.extend([exr, png]);
    }
    Ok(files)
}

pub fn summary(r: &BakeReport) -> String {
    let probes = match &r.probes {
        Some(p) => format!(
            "; {} irradiance probes ({} moved out of geometry, {} invalid) in {:.2} s",
            p.probes, p.moved, p.invalid, p.seconds
        ),
        None => String::new(),
    };
    let bake = format!(
        "{} triangles ({} degenerate skipped), {} batches, {} pages, {} texels ({} baked), {} rays, \
         {} → {} vertices, {:.2} s on {} threads",
        r.triangles,
        r.degenerate_triangles,
        r.batches,
        r.pages,
        r.texels,
        r.baked_texels,
        r.rays,
        r.vertices_in,
        r.vertices_out,
        r.seconds,
        r.threads
    );
    bake + &probes
}
