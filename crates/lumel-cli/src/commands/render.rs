//! The commands that draw baked scenes: `render`, `view` and `compare`, and what they share
//! with `demo` and the gallery (cameras, render options, PNG and HDR files).

use crate::steps::{baked, check_output_file, load, preset_names};
use crate::{BakeOptions, CameraArgs, CompareArgs, RenderArgs, ViewArgs};
use anyhow::{bail, Context, Result};
use glam::Vec3;
use lumel_io::{codec::hdr, fs::atomic};
use lumel_render::{compare::HdrComparison, HdrImage, RenderOptions, Renderer};
use lumel_scene::{Camera, Lightmap, LightmapFilter, Scene};
use lumel_viewer::ViewerOptions;
use std::path::Path;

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

pub(crate) fn pick_camera(scene: &Scene, c: &CameraArgs) -> Result<Camera> {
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
    write_png(&image, out)?;
    eprintln!(
        "rendered {}x{}: {} draw calls, {} texture binds, {} triangles, exposure {:.4}",
        size.0, size.1, stats.draw_calls, stats.texture_binds, stats.triangles, opts.exposure
    );
    Ok(())
}

/// What `lumel render -o FILE` writes, from the file's extension.
enum RenderOutput {
    /// Tone-mapped sRGB.
    Png,
    /// Linear radiance (cd/m², RGB f32): before exposure and the tone map, black where nothing
    /// is drawn.
    Exr,
}

impl RenderOutput {
    /// From `path`'s extension, after checking it is one of those.
    fn of(path: &Path) -> Result<Self> {
        check_output_file(path, &["png", "exr"], "tone-mapped sRGB or linear radiance")?;
        Ok(if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
            Self::Exr
        } else {
            Self::Png
        })
    }
}

pub fn render(a: RenderArgs) -> Result<()> {
    let output = RenderOutput::of(&a.output)?;
    let size = parse_size(&a.size)?;
    check_ao_strength(a.ao_strength)?;
    let scene = if a.unlit { load(&a.scene, &a.bake.load)? } else { baked(&a.scene, &a.bake)? };
    let camera = pick_camera(&scene, &a.camera)?;
    if !a.time.is_finite() {
        bail!("--time {}: not a number of seconds", a.time);
    }
    let opts = RenderOptions { time: a.time, ..render_options(&scene, a.exposure, a.unlit, a.ao_strength)? };
    match output {
        RenderOutput::Png => render_to_png(&scene, &camera, size, &opts, &a.output),
        RenderOutput::Exr => {
            let (image, _, stats) =
                Renderer::new(&scene)?.render_hdr(&camera, size.0, size.1, &linear(opts))?;
            write_hdr_image(&a.output, &image)?;
            eprintln!(
                "rendered {}x{} linear radiance: {} draw calls, {} texture binds, {} triangles",
                size.0, size.1, stats.draw_calls, stats.texture_binds, stats.triangles
            );
            Ok(())
        }
    }
}

pub fn view(a: ViewArgs) -> Result<()> {
    check_ao_strength(a.ao_strength)?;
    if let Some(shot) = &a.screenshot {
        check_output_file(shot, &["png"], "the screenshot, sRGB")?;
    }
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
    Ok(lumel_viewer::run_viewer(scene, opts)?)
}

/// The viewer's presets: each bakes with the view's own flags, lit as that preset.
fn view_presets(a: &ViewArgs) -> Result<Option<lumel_viewer::Presets>> {
    let names = preset_names(&a.scene, &a.bake.load)?;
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
    let bake: lumel_viewer::PresetBaker = std::sync::Arc::new(move |name| baker(name).map_err(Into::into));
    Ok(Some(lumel_viewer::Presets { names, current, bake }))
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

/// `opts` for reading back linear radiance: exposure 1, black where nothing is drawn.
fn linear(opts: RenderOptions) -> RenderOptions {
    RenderOptions { exposure: 1.0, clear_color: [0.0, 0.0, 0.0, 1.0], ..opts }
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
    let (hdr, _, _) =
        renderer.render_hdr(camera, size.0 * n, size.1 * n, &linear(RenderOptions::default()))?;
    Ok((hdr.downsample(n), n))
}

/// Luminance above which a reference pixel shows an emitter: a tenth of the brightest
/// emissive material's (none: every pixel is a surface).
pub fn emitter_threshold(scene: &Scene) -> f32 {
    let brightest =
        scene.materials.iter().map(|m| lumel_render::color::luminance(m.emissive)).fold(0.0f32, f32::max);
    if brightest > 0.0 {
        0.1 * brightest
    } else {
        f32::INFINITY
    }
}

pub fn compare(a: CompareArgs) -> Result<()> {
    for out in [&a.output, &a.reference_png, &a.diff].into_iter().flatten() {
        check_output_file(out, &["png"], "tone-mapped sRGB")?;
    }
    if let Some(out) = &a.hdr_output {
        check_output_file(out, &["exr"], "linear radiance")?;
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
