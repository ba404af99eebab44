//! The commands that load, bake, write and render scenes.

use crate::progress::BakeProgress;
use crate::{
    BakeArgs, BakeOptions, CameraArgs, CompareArgs, DemoArgs, InfoArgs, RenderArgs, Uv2Invalid, Uv2Source,
    ViewArgs,
};
use anyhow::{bail, Context, Result};
use glam::Vec3;
use lumel_atlas::{Atlas, AtlasSettings, ChartSettings, FromFileSettings, GridSettings, OnInvalid};
use lumel_bake::{AoSettings, BakeReport, BakeSettings, Samples};
use lumel_render::{compare::HdrComparison, HdrImage, RenderOptions, Renderer, ViewerOptions};
use lumel_scene::{atomic, gltf_export, hdr, Camera, Lightmap, LightmapFilter, LoadOptions, Scene};
use std::path::{Path, PathBuf};

impl BakeOptions {
    /// When `scene` is a lumel.toml, takes its `[bake]` keys for the options whose flag
    /// `given(id)` says the command line did not set.
    pub fn apply_manifest(&mut self, scene: &str, given: &dyn Fn(&str) -> bool) -> Result<()> {
        if !scene.to_ascii_lowercase().ends_with(".toml") {
            return Ok(());
        }
        let b = lumel_scene::manifest::read_manifest_with(scene.as_ref(), &load_options())?.bake;
        let unset = |id: &str| !given(id);
        if let Some(v) = b.texel_size.filter(|_| unset("texel_size")) {
            self.texel_size = Some(v);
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
            texel_size: self.texel_size,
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
                    texel_size: self.texel_size,
                    max_page_size: self.max_page_size,
                    max_pages: self.max_pages,
                    ..Default::default()
                }))
            }
            other => bail!("unknown atlas mode '{other}' (available: charts, grid)"),
        }
    }

    fn check_texel_options(&self) -> Result<()> {
        if let Some(t) = self.texel_size.filter(|t| !(t.is_finite() && *t > 0.0)) {
            bail!("--texel-size {t}: expected a positive number of metres per texel");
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
            let (threads, directional) = (self.threads, self.directional);
            return Ok(BakeSettings { threads, directional, tile_size, ..BakeSettings::direct_only() });
        }
        let d = BakeSettings::default();
        if self.samples == 0 || self.indirect_samples == 0 {
            bail!("--samples and --indirect-samples must be at least 1");
        }
        if let Some(a) = self.ao_distance.filter(|a| !(a.is_finite() && *a > 0.0)) {
            bail!("--ao-distance {a}: expected a positive number of metres");
        }
        let samples = |n: u32, s: Samples| Samples { min: n, max: if n == 1 { 1 } else { 4 * n }, ..s };
        Ok(BakeSettings {
            threads: self.threads,
            bounces: self.bounces,
            direct_samples: samples(self.samples, d.direct_samples),
            indirect_samples: samples(self.indirect_samples, d.indirect_samples),
            ao: self.ao_distance.map(|distance| AoSettings { distance, ..Default::default() }),
            denoise: if self.no_denoise { None } else { d.denoise.clone() },
            directional: self.directional,
            tile_size,
            ..d
        })
    }
}

/// What scene files may reach (`--allow-dir`, `--max-memory`), set once from the command line.
static LOAD_OPTIONS: std::sync::OnceLock<LoadOptions> = std::sync::OnceLock::new();

pub fn set_load_options(allow_dirs: &[PathBuf], max_memory: &str) -> Result<()> {
    let max_memory = lumel_scene::parse_size(max_memory).map_err(|e| anyhow::anyhow!("--max-memory {e}"))?;
    if let Some(d) = allow_dirs.iter().find(|d| !d.is_dir()) {
        bail!("--allow-dir {}: no such folder", d.display());
    }
    let opts = LoadOptions { allow_dirs: allow_dirs.to_vec(), max_memory };
    LOAD_OPTIONS.set(opts).map_err(|_| anyhow::anyhow!("load options set twice"))
}

pub fn load_options() -> LoadOptions {
    LOAD_OPTIONS.get().cloned().unwrap_or_default()
}

/// Loads a scene file or built-in scene.
pub fn load(spec: &str) -> Result<Scene> {
    Ok(lumel_scene::load_with(spec, &load_options())?)
}

/// Loads a scene as a bake lights it: a manifest as its `--preset` (default: its first).
pub fn load_lit(spec: &str, opts: &BakeOptions) -> Result<Scene> {
    Ok(lumel_scene::load_preset(spec, &load_options(), opts.preset.as_deref())?)
}

/// Lays out the lightmap UVs; prints what the check of a file's TEXCOORD_1 warns about.
pub fn layout(scene: &Scene, opts: &BakeOptions) -> Result<Atlas> {
    let atlas = lumel_atlas::layout(scene, &opts.atlas_settings()?)?;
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

/// A bake with its atlas, for the report.
pub struct Baked {
    pub scene: Scene,
    pub report: BakeReport,
    pub atlas: Atlas,
    pub layout_seconds: f64,
}

/// [`bake_scene`], keeping the atlas and the layout's wall time.
pub fn bake_atlas(scene: &Scene, opts: &BakeOptions) -> Result<Baked> {
    let with_sky;
    let scene = match &opts.sky {
        Some(spec) => {
            let sky = lumel_scene::parse_sky(spec, opts.sky_intensity).context("--sky")?;
            with_sky = Scene { sky, ..scene.clone() };
            &with_sky
        }
        None => scene,
    };
    let t = std::time::Instant::now();
    let atlas = layout(scene, opts)?;
    let layout_seconds = t.elapsed().as_secs_f64();
    let progress = BakeProgress::new(opts.quiet);
    // One budget bounds the process: the bake gets `--max-memory` less the scene loaded.
    let mut settings = opts.bake_settings()?;
    settings.max_memory = Some(load_options().max_memory);
    settings.held_bytes = lumel_bake::memory::scene_bytes(scene);
    let result = lumel_bake::bake(&atlas, &settings, &|done, total| progress.update(done, total));
    progress.finish();
    let (pages, mut report) = result?;
    report.vertices_in = atlas.vertices_in;
    report.vertices_out = atlas.vertices_out;
    let mut baked = lumel_bake::baked_scene(&atlas, pages);
    lumel_bake::light_billboards(&mut baked);
    Ok(Baked { scene: baked, report, atlas, layout_seconds })
}

fn is_baked(scene: &Scene) -> bool {
    scene.materials.iter().any(|m| m.lightmap.is_some()) && !scene.lightmaps.is_empty()
}

/// The names of a manifest's lighting presets (none for other scenes).
pub fn preset_names(spec: &str) -> Result<Vec<String>> {
    if !spec.to_ascii_lowercase().ends_with(".toml") {
        return Ok(Vec::new());
    }
    let m = lumel_scene::manifest::read_manifest_with(spec.as_ref(), &load_options())?;
    Ok(m.presets.into_iter().map(|p| p.name).collect())
}

/// The scene with lightmaps: as loaded when it already has them (and no preset relights
/// it), else baked now.
pub(crate) fn baked(spec: &str, opts: &BakeOptions) -> Result<Scene> {
    let scene = load_lit(spec, opts)?;
    if is_baked(&scene) && preset_names(spec)?.is_empty() {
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

pub fn bake(a: BakeArgs) -> Result<()> {
    if a.shard.shard.is_some() {
        if a.dump_atlas.is_some() || a.report.is_some() {
            bail!("--dump-atlas and --report go with lumel merge of the last pass or an unsharded bake, not with --shard");
        }
        return crate::shard::bake(&a.scene, &a.shard, &a.bake, &a.output, a.json);
    }
    if a.resume {
        if a.dump_atlas.is_some() || a.report.is_some() {
            bail!("--dump-atlas and --report do not go with --resume yet: bake without it for them");
        }
        return crate::resume::bake(&a.scene, &a.bake, (&a.output, &a.encoding.export()), a.json);
    }
    check_output(&a.output)?;
    let staging = a.report.as_deref().map(crate::report::Staging::create).transpose()?;
    let mut clock = crate::report::Clock::start();
    let scene = clock.stage("load", || load_lit(&a.scene, &a.bake))?;
    let b = bake_atlas(&scene, &a.bake)?;
    clock.bake(&b);
    if let Some(dir) = &a.dump_atlas {
        clock.stage("dump atlas", || dump_atlas(&b.scene, dir))?;
    }
    if let Some(s) = &staging {
        clock.stage("report images", || crate::report::write_images(s, &b))?;
    }
    clock.stage("export", || crate::stall::write_glb(&b.scene, &a.output, &a.encoding.export()))?;
    if let Some(s) = staging {
        crate::report::finish(s, &a, &b, &clock.finish())?;
    }
    let mut report = b.report;
    report.peak_rss_bytes = lumel_bake::memory::peak_rss().unwrap_or(0);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else if !a.bake.quiet {
        eprintln!("{}", summary(&report));
        eprintln!("wrote {}", a.output.display());
        if let Some(dir) = &a.report {
            eprintln!("wrote {}", dir.join("index.html").display());
        }
    }
    Ok(())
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
    format!(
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
    )
}

fn parse_vec3(s: &str, what: &str) -> Result<Vec3> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{what} '{s}': expected x,y,z"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(*x, *y, *z)),
        _ => bail!("{what} '{s}': expected three finite numbers x,y,z"),
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s.split_once(['x', 'X']).with_context(|| format!("size '{s}': expected WxH"))?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        bail!("size '{s}': width and height must be 1..16384");
    }
    Ok((w, h))
}

fn pick_camera(scene: &Scene, c: &CameraArgs) -> Result<Camera> {
    if let (Some(from), Some(to)) = (&c.look_from, &c.look_at) {
        let (from, to) = (parse_vec3(from, "--look-from")?, parse_vec3(to, "--look-at")?);
        if from.distance(to) <= 0.0 {
            bail!("--look-from and --look-at are the same point");
        }
        let mut cam = Camera::look_at("cli", from, to, c.fov.to_radians());
        if cam.forward.cross(cam.up).length() < 1e-4 {
            cam.up = Vec3::Z;
        }
        return Ok(cam);
    }
    match c.camera {
        Some(i) => scene.cameras.get(i).cloned().with_context(|| {
            format!("camera {i} does not exist ({} cameras in the scene)", scene.cameras.len())
        }),
        None => Ok(scene.cameras.first().cloned().unwrap_or_else(|| scene.default_camera())),
    }
}

fn check_ao_strength(s: f32) -> Result<()> {
    if !(0.0..=1.0).contains(&s) {
        bail!("--ao-strength {s}: expected a number from 0 to 1");
    }
    Ok(())
}

pub(crate) fn render_options(
    scene: &Scene,
    exposure: Option<f32>,
    unlit: bool,
    ao_strength: f32,
) -> Result<RenderOptions> {
    check_ao_strength(ao_strength)?;
    if ao_strength > 0.0 && !scene.lightmaps.iter().any(|l| l.ao.is_some()) {
        eprintln!("warning: --ao-strength: the scene has no baked AO channel (bake with --ao-distance)");
    }
    let exposure = exposure.unwrap_or_else(|| lumel_render::auto_exposure(scene));
    // Where nothing is drawn: a uniform sky's radiance as exposed (the tone map is about
    // linear that low), else a muted evening sky (linear display colour).
    let clear_color = match &scene.sky {
        Some(lumel_scene::Sky::Uniform(l)) if !unlit => (*l * exposure).min(Vec3::ONE).extend(1.0).to_array(),
        _ => [0.18, 0.26, 0.42, 1.0],
    };
    Ok(RenderOptions { exposure, lightmap: !unlit, ao_strength, clear_color, ..Default::default() })
}

/// Renders one view and writes it atomically as PNG.
pub(crate) fn render_to_png(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    opts: &RenderOptions,
    out: &Path,
) -> Result<()> {
    let (image, stats) = lumel_render::render_offscreen(scene, camera, size.0, size.1, opts)?;
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).context("PNG encoding")?;
    atomic::write(out, &png).with_context(|| format!("{}: cannot write", out.display()))?;
    eprintln!(
        "rendered {}x{}: {} draw calls, {} texture binds, {} triangles, exposure {:.4}",
        size.0, size.1, stats.draw_calls, stats.texture_binds, stats.triangles, opts.exposure
    );
    Ok(())
}

pub fn render(a: RenderArgs) -> Result<()> {
    check_output(&a.output)?;
    let size = parse_size(&a.size)?;
    check_ao_strength(a.ao_strength)?;
    let scene = if a.unlit { load(&a.scene)? } else { baked(&a.scene, &a.bake)? };
    let camera = pick_camera(&scene, &a.camera)?;
    if !a.time.is_finite() {
        bail!("--time {}: not a number of seconds", a.time);
    }
    let opts = RenderOptions { time: a.time, ..render_options(&scene, a.exposure, a.unlit, a.ao_strength)? };
    render_to_png(&scene, &camera, size, &opts, &a.output)
}

pub fn view(a: ViewArgs) -> Result<()> {
    check_ao_strength(a.ao_strength)?;
    let scene = baked(&a.scene, &a.bake)?;
    let (width, height) = parse_size(&a.size)?;
    if let Some(n) = a.camera.filter(|&n| n >= scene.cameras.len()) {
        bail!("--camera {n}: the scene has {} camera(s)", scene.cameras.len());
    }
    let presets = view_presets(&a)?;
    let opts = ViewerOptions {
        render: render_options(&scene, a.exposure, false, a.ao_strength)?,
        width,
        height,
        exit_after_frames: a.frames,
        screenshot_on_exit: a.screenshot,
        overlay: !a.no_overlay,
        camera: a.camera,
        presets,
        ..Default::default()
    };
    Ok(lumel_render::run_viewer(scene, opts)?)
}

/// The viewer's presets: each bakes with the view's own flags, lit as that preset.
fn view_presets(a: &ViewArgs) -> Result<Option<lumel_render::Presets>> {
    let names = preset_names(&a.scene)?;
    if names.is_empty() {
        return Ok(None);
    }
    let current = match &a.bake.preset {
        Some(p) => names.iter().position(|n| n == p).unwrap_or(0),
        None => 0,
    };
    let (spec, bake, exposure, ao) = (a.scene.clone(), a.bake.clone(), a.exposure, a.ao_strength);
    let baker = move |name: &str| -> Result<(Scene, RenderOptions)> {
        let opts = BakeOptions { preset: Some(name.to_string()), quiet: true, ..bake.clone() };
        let scene = baked(&spec, &opts)?;
        let start = render_options(&scene, exposure, false, ao)?;
        Ok((scene, start))
    };
    let bake: lumel_render::PresetBaker =
        std::sync::Arc::new(move |name| baker(name).map_err(|e| format!("{e:#}")));
    Ok(Some(lumel_render::Presets { names, current, bake }))
}

pub fn demo(a: DemoArgs) -> Result<()> {
    let size = parse_size(&a.size)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("{}: cannot create folder", a.out.display()))?;
    let scene = load("builtin:cloister")?;
    let (baked, report) = bake_scene(&scene, &a.bake)?;
    gltf_export::write_glb(&baked, &a.out.join("demo.glb"))?;
    dump_atlas(&baked, &a.out)?;
    let camera =
        pick_camera(&baked, &CameraArgs { camera: None, look_from: None, look_at: None, fov: 50.0 })?;
    let opts = render_options(&baked, None, false, 0.0)?;
    render_to_png(&baked, &camera, size, &opts, &a.out.join("demo.png"))?;
    // The paper's figure 20: the water, the car and the chrome ball, then 4 s later.
    let fountain = baked.cameras.iter().find(|c| c.name == "fountain").context("no fountain camera")?;
    for (t, name) in [(0.0, "demo-reflections.png"), (4.0, "demo-reflections-4s.png")] {
        render_to_png(&baked, fountain, size, &RenderOptions { time: t, ..opts.clone() }, &a.out.join(name))?;
    }
    if let Some(dir) = &a.gallery {
        crate::gallery::write(dir, size, &a.bake, &baked)?;
        println!("wrote the gallery to {}/index.md", dir.display());
    }
    let text = summary(&report);
    let json = serde_json::json!({ "scene": "builtin:cloister", "report": report, "summary": text });
    atomic::write(&a.out.join("summary.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    println!("{text}");
    println!(
        "wrote {}/{{demo.glb, demo.png, demo-reflections.png, demo-reflections-4s.png, atlas-*.png, atlas-*.exr, summary.json}}",
        a.out.display()
    );
    Ok(())
}

pub fn info(a: InfoArgs) -> Result<()> {
    let scene = load_lit(&a.scene, &a.bake)?;
    let start = std::time::Instant::now();
    let atlas = layout(&scene, &a.bake)?;
    let layout_seconds = start.elapsed().as_secs_f64();
    let texels: u64 = atlas.pages.iter().map(|p| p.texel_count() as u64).sum();
    let mut info = serde_json::json!({
        "scene": scene.name,
        "triangles": scene.triangle_count(),
        "degenerate_triangles": scene.degenerate_triangles,
        "materials": scene.materials.len(),
        "lights": scene.lights.len(),
        "cameras": scene.cameras.len(),
        "batches": atlas.scene.meshes.len(),
        "pages": atlas.pages.len(),
        "page_sizes": atlas.pages.iter().map(|p| format!("{}x{}", p.width, p.height)).collect::<Vec<_>>(),
        "uv2": match &atlas.uv2 {
            None => "generate".to_string(),
            Some(r) if r.fell_back => "generate (fallback: the file's TEXCOORD_1 failed the check)".into(),
            Some(_) => "from-file (TEXCOORD_1)".into(),
        },
        "atlas": if atlas.uv2.as_ref().is_some_and(|r| !r.fell_back) { "from-file" } else { a.bake.atlas.as_str() },
        "charts": atlas.charts,
        "texels": texels,
        "covered_texels": atlas.covered_texels,
        "utilisation": (atlas.utilisation() * 1000.0).round() / 1000.0,
        "layout_seconds": (layout_seconds * 1000.0).round() / 1000.0,
        "vertices_in": atlas.vertices_in,
        "vertices_out": atlas.vertices_out,
    });
    if let (Some(r), Some(map)) = (&atlas.uv2, info.as_object_mut()) {
        map.insert("uv2_check".into(), r.summary().into());
        map.insert("uv2_problems".into(), r.lines().into());
    }
    let presets = preset_names(&a.scene)?;
    if let (false, Some(map)) = (presets.is_empty(), info.as_object_mut()) {
        map.insert("presets".into(), presets.into());
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else if let Some(map) = info.as_object() {
        for (k, v) in map {
            println!("{k:>22}: {v}");
        }
    }
    Ok(())
}

pub(crate) fn write_png(image: &image::RgbaImage, out: &Path) -> Result<()> {
    let mut png = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).context("PNG encoding")?;
    atomic::write(out, &png).with_context(|| format!("{}: cannot write", out.display()))
}

/// Reads an RGB OpenEXR as an opaque linear image.
pub fn read_hdr_image(path: &Path) -> Result<HdrImage> {
    let lm = hdr::read_exr(path)?;
    Ok(HdrImage::from_rgb(lm.width, lm.height, &lm.texels))
}

/// Writes the RGB of a linear image as a 32-bit float OpenEXR.
pub fn write_hdr_image(path: &Path, image: &HdrImage) -> Result<()> {
    let mut lm = Lightmap::new(image.width, image.height, LightmapFilter::Nearest);
    lm.texels = image.rgb();
    Ok(hdr::write_exr(path, &lm)?)
}

/// Lumel's view of `scene` in linear HDR at `size`, box-filtered from `supersample`² samples a
/// pixel (fewer when the device's largest texture is smaller): the image and the factor used.
pub fn render_linear(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    supersample: u32,
) -> Result<(HdrImage, u32)> {
    let mut renderer = Renderer::new(scene)?;
    let max = renderer.gpu().device.limits().max_texture_dimension_2d;
    let n = supersample.min(max / size.0.max(size.1)).max(1);
    let opts = RenderOptions { exposure: 1.0, clear_color: [0.0, 0.0, 0.0, 1.0], ..Default::default() };
    let (hdr, _, _) = renderer.render_hdr(camera, size.0 * n, size.1 * n, &opts)?;
    Ok((hdr.downsample(n), n))
}

/// Luminance above which a reference pixel shows an emitter: a tenth of the brightest
/// emissive material's (none: every pixel is a surface).
pub fn emitter_threshold(scene: &Scene) -> f32 {
    let brightest = scene
        .materials
        .iter()
        .map(|m| lumel_render::color::luminance(m.emissive.to_array()))
        .fold(0.0f32, f32::max);
    if brightest > 0.0 {
        0.1 * brightest
    } else {
        f32::INFINITY
    }
}

pub fn compare(a: CompareArgs) -> Result<()> {
    for out in [&a.output, &a.reference_png, &a.diff, &a.hdr_output].into_iter().flatten() {
        check_output(out)?;
    }
    if !(1..=16).contains(&a.supersample) {
        bail!("--supersample {}: expected 1..16", a.supersample);
    }
    let reference = read_hdr_image(&a.reference)?;
    let size = (reference.width, reference.height);
    let scene = baked(&a.scene, &a.bake)?;
    let camera = pick_camera(&scene, &a.camera)?;
    let start = std::time::Instant::now();
    let (render, supersample) = render_linear(&scene, &camera, size, a.supersample)?;
    if supersample < a.supersample {
        eprintln!("warning: --supersample {} lowered to {supersample} (largest texture)", a.supersample);
    }
    let render_seconds = start.elapsed().as_secs_f64();
    let exposure = a.exposure.unwrap_or_else(|| lumel_render::exposure::image_exposure(&reference));
    if !(exposure.is_finite() && exposure > 0.0) {
        bail!("--exposure {exposure}: expected a positive number");
    }
    let threshold = emitter_threshold(&scene);
    let c: HdrComparison = lumel_render::compare::compare_hdr(&render, &reference, exposure, threshold);
    let (mine, theirs) = (render.tonemap(exposure), reference.tonemap(exposure));
    if let Some(p) = &a.output {
        write_png(&mine, p)?;
    }
    if let Some(p) = &a.reference_png {
        write_png(&theirs, p)?;
    }
    if let Some(p) = &a.diff {
        write_png(&lumel_render::compare::diff_image(&mine, &theirs, 4.0), p)?;
    }
    if let Some(p) = &a.hdr_output {
        write_hdr_image(p, &render)?;
    }
    if a.json {
        let json = serde_json::json!({
            "scene": a.scene,
            "reference": a.reference,
            "width": size.0,
            "height": size.1,
            "supersample": supersample,
            "exposure": c.exposure,
            "psnr_db": c.psnr,
            "max_abs_diff": c.max_abs_diff,
            "rmse": c.rmse,
            "rmse_surfaces": c.rmse_surfaces,
            "surface_pixels": c.surface_pixels,
            "reference_mean_surfaces": c.reference_mean_surfaces,
            "mean_ratio_surfaces": c.mean_ratio_surfaces,
            "emitter_threshold": if threshold.is_finite() { Some(threshold) } else { None },
            "render_seconds": render_seconds,
        });
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        println!(
            "{} vs {}: {}x{} (lumel {}x{} samples a pixel, box filter), exposure {:.6}",
            a.scene,
            a.reference.display(),
            size.0,
            size.1,
            supersample,
            supersample,
            c.exposure
        );
        println!(
            "  PSNR {:.2} dB (8-bit sRGB after lumel's tone map; max difference {})",
            c.psnr, c.max_abs_diff
        );
        println!("  RMSE of linear radiance: {:.4} cd/m² over all pixels", c.rmse);
        println!(
            "  RMSE of linear radiance: {:.4} cd/m² over the {} pixels without emitters \
             ({:.2}% of the reference's mean luminance {:.4} cd/m² there; lumel/reference mean {:.4})",
            c.rmse_surfaces,
            c.surface_pixels,
            100.0 * c.rmse_surfaces / c.reference_mean_surfaces,
            c.reference_mean_surfaces,
            c.mean_ratio_surfaces
        );
    }
    if let Some(min) = a.min_psnr {
        if c.psnr < min {
            bail!("PSNR {:.2} dB is below --min-psnr {min}", c.psnr);
        }
    }
    Ok(())
}
