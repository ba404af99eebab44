//! `lumel demo --gallery DIR`: the paper's results (its section 3) reproduced, each a PNG with
//! a JSON of its settings beside it and an `index.md` listing them:
//!
//! | file | paper | what |
//! |---|---|---|
//! | `fig11-13-materials.png` | figs. 11–13 | ice, ageing stains, rust, AO dirt (texture stages) |
//! | `fig15-smoke.png`, `fig15-sheet.png` | fig. 15 | the smoke flipbook over the brazier, and its sheet |
//! | `fig16-lights.png` | fig. 16 | several lights with cast shadows (16 point lights) |
//! | `fig17-tree-shadows.png` | fig. 17 | baked shadows of textured tree cards |
//! | `fig18-*.png` | fig. 18 | lumel's lightmapped render, a path-traced reference, their difference |
//! | `fig19-night.png` | fig. 19 | a night exterior lit by many lamps |
//! | `fig20-reflections.png` | fig. 20 | water and a vehicle reflecting static cube maps |
//! | `probes-sun.png`, `probes-shade.png` | — | a moving ball lit by the irradiance probes, in the sun and in the parapet's shadow |

use crate::commands::render::{self, render_options, render_to_png, write_png};
use crate::steps::{self, bake_scene};
use crate::BakeOptions;
use anyhow::{Context, Result};
use glam::Vec3;
use lumel_io::fs::atomic;
use lumel_render::RenderOptions;
use lumel_scene::{Camera, Scene};
use serde_json::{json, Value};
use std::path::Path;

/// Mitsuba 3's direct-light render of the Cornell box with lumel's 4×4 point lights
/// (`tools/mitsuba_cornell.py --mode direct-points`), 256², linear.
const MITSUBA_DIRECT: &[u8] = include_bytes!("../tests/reference/cornell-mitsuba-direct.exr");

struct Gallery<'a> {
    dir: &'a Path,
    size: (u32, u32),
    bake: &'a BakeOptions,
    index: Vec<(String, String, String)>,
}

impl Gallery<'_> {
    /// Renders `camera` of `scene` at `time` to `name.png` with `name.json`.
    fn figure(
        &mut self,
        name: &str,
        paper: &str,
        title: &str,
        scene: &Scene,
        camera: &Camera,
        time: f32,
    ) -> Result<()> {
        let opts = RenderOptions { time, ..render_options(scene, None, false, 0.0)? };
        render_to_png(scene, camera, self.size, &opts, &self.dir.join(format!("{name}.png")))?;
        let settings = json!({
            "scene": scene.name, "camera": camera_json(camera), "time_s": time,
            "size": [self.size.0, self.size.1], "exposure": opts.exposure, "bake": self.bake,
        });
        self.note(name, paper, title, settings)
    }

    fn note(&mut self, name: &str, paper: &str, title: &str, mut settings: Value) -> Result<()> {
        settings["figure"] = json!(paper);
        settings["title"] = json!(title);
        let path = self.dir.join(format!("{name}.json"));
        atomic::write(&path, serde_json::to_string_pretty(&settings)?.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
        self.index.push((name.into(), paper.into(), title.into()));
        Ok(())
    }
}

fn camera_json(c: &Camera) -> Value {
    json!({ "name": c.name, "position": c.position.to_array(), "forward": c.forward.to_array(), "yfov_deg": c.yfov.to_degrees() })
}

fn look(name: &str, from: Vec3, at: Vec3) -> Camera {
    let mut c = Camera::look_at(name, from, at, 50f32.to_radians());
    (c.znear, c.zfar) = (0.05, 100.0);
    c
}

fn camera<'s>(scene: &'s Scene, name: &str) -> Result<&'s Camera> {
    scene.cameras.iter().find(|c| c.name == name).with_context(|| format!("{}: no camera {name}", scene.name))
}

/// Writes the gallery of `cloister` (the demo's baked cloister) and of the scenes it bakes
/// here into `dir`: all of it, or on failure nothing (the figures are made in a staging folder
/// inside `dir` and moved into place, `index.md` last, only once every one is done).
pub fn write(dir: &Path, size: (u32, u32), bake: &BakeOptions, cloister: &Scene) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    let staging = dir.join(format!(".lumel-gallery-{}", std::process::id()));
    std::fs::create_dir_all(&staging)
        .with_context(|| format!("{}: cannot create folder", staging.display()))?;
    let result = figures(&staging, size, bake, cloister).and_then(|()| commit(&staging, dir));
    let _ = std::fs::remove_dir_all(&staging);
    result
}

/// Moves every file of `staging` into `dir`, `index.md` last.
fn commit(staging: &Path, dir: &Path) -> Result<()> {
    let mut files: Vec<_> = std::fs::read_dir(staging)
        .with_context(|| format!("{}: cannot list", staging.display()))?
        .map(|e| e.map(|e| e.file_name()))
        .collect::<std::io::Result<_>>()?;
    files.sort_by_key(|f| (f == "index.md", f.clone()));
    for f in files {
        let to = dir.join(&f);
        std::fs::rename(staging.join(&f), &to).with_context(|| format!("{}: cannot write", to.display()))?;
    }
    Ok(())
}

fn figures(dir: &Path, size: (u32, u32), bake: &BakeOptions, cloister: &Scene) -> Result<()> {
    let mut g = Gallery { dir, size, bake, index: Vec::new() };

    let stones = look("stonework", Vec3::new(2.6, 1.25, 2.2), Vec3::new(-0.2, 0.7, -0.6));
    g.figure(
        "fig11-13-materials",
        "figures 11-13",
        "Texture stages: ice on the fountain, ageing stains, rust at the capitals, AO dirt in the paving",
        cloister,
        &stones,
        0.0,
    )?;
    let smoke = look("smoke", Vec3::new(3.9, 1.3, -6.5), Vec3::new(1.2, 1.7, -7.7));
    g.figure(
        "fig15-smoke",
        "figure 15",
        "An animated smoke flipbook (lit by the gallery's baked light) over a brazier's additive flames",
        cloister,
        &smoke,
        2.0,
    )?;
    if let Some(set) = cloister.billboards.iter().find(|b| b.name == "brazier smoke") {
        let t = &cloister.textures[set.sheet];
        let sheet = image::RgbaImage::from_raw(t.width, t.height, t.rgba8.clone()).context("smoke sheet")?;
        write_png(&sheet, &dir.join("fig15-sheet.png"))?;
    }
    g.figure(
        "fig17-tree-shadows",
        "figure 17",
        "Baked shadows of trees made of textured, alpha-tested cards",
        cloister,
        camera(cloister, "brazier")?,
        2.0,
    )?;
    // The stone ball in the sun by the fountain, then in the south parapet's shadow: the
    // irradiance probes light it as the floor round it.
    let probes = look("probes", Vec3::new(5.6, 2.6, 6.0), Vec3::new(1.8, 0.3, 2.6));
    for (name, time, title) in [
        ("probes-sun", 3.0, "A moving ball lit by the baked irradiance probes: in the sun"),
        ("probes-shade", 8.0, "The same ball five seconds later, in the parapet's shadow"),
    ] {
        g.figure(name, "light probes", title, cloister, &probes, time)?;
    }
    g.figure("fig20-reflections", "figure 20", "Water under an animated normal map and a glossy car reflecting static cube maps; a chrome ball with a dynamic one", cloister, camera(cloister, "fountain")?, 0.0)?;

    let lights = bake_scene(&steps::load("builtin:cornell-points", &bake.load)?, bake)?.0;
    g.figure(
        "fig16-lights",
        "figure 16",
        "Sixteen point lights with cast shadows",
        &lights,
        &lights.cameras[0],
        0.0,
    )?;

    let night = bake_scene(&steps::load("builtin:cloister-night", &bake.load)?, bake)?.0;
    g.figure(
        "fig19-night",
        "figure 19",
        "A night exterior lit by many lamps",
        &night,
        camera(&night, "courtyard")?,
        0.0,
    )?;

    compare_figure(&mut g)?;
    index(&g)
}

/// Figure 18: lumel's paper bake of the Cornell box under 16 point lights beside Mitsuba's
/// path-traced direct light of the same scene and camera, their difference and PSNR.
fn compare_figure(g: &mut Gallery) -> Result<()> {
    let reference_path = g.dir.join("fig18-reference.exr");
    atomic::write(&reference_path, MITSUBA_DIRECT)
        .with_context(|| format!("{}: cannot write", reference_path.display()))?;
    let reference = render::read_hdr_image(&reference_path)?;
    let opts = BakeOptions { paper_bake: true, ..g.bake.clone() };
    let scene = bake_scene(&steps::load("builtin:cornell-points", &opts.load)?, &opts)?.0;
    let (render, supersample) =
        render::render_linear(&scene, &scene.cameras[0], (reference.width, reference.height), 4)?;
    let exposure = lumel_render::exposure::image_exposure(&reference);
    let c =
        lumel_render::compare::compare_hdr(&render, &reference, exposure, render::emitter_threshold(&scene));
    let (mine, theirs) = (render.tonemap(exposure), reference.tonemap(exposure));
    write_png(&mine, &g.dir.join("fig18-lumel.png"))?;
    write_png(&theirs, &g.dir.join("fig18-mitsuba.png"))?;
    write_png(&lumel_render::compare::diff_image(&mine, &theirs, 4.0), &g.dir.join("fig18-difference.png"))?;
    let settings = json!({
        "scene": "builtin:cornell-points", "bake": opts, "size": [reference.width, reference.height],
        "supersample": supersample, "exposure": exposure, "psnr_db": c.psnr, "rmse_surfaces": c.rmse_surfaces,
        "mean_ratio_surfaces": c.mean_ratio_surfaces,
        "reference": "Mitsuba 3 path tracer, direct light of the same 16 point lights (tools/mitsuba_cornell.py --mode direct-points)",
        "difference": "|lumel − Mitsuba| × 4, 8-bit sRGB",
    });
    let title = format!(
        "lumel's real-time lightmapped render against a Mitsuba 3 path-traced reference: PSNR {:.1} dB",
        c.psnr
    );
    g.note("fig18-lumel", "figure 18", &title, settings)
}

fn index(g: &Gallery) -> Result<()> {
    let mut md = String::from("# lumel gallery\n\nThe paper's results, reproduced by `lumel demo --gallery`. Each image has its settings in the JSON file of the same name.\n\n");
    for (name, paper, title) in &g.index {
        md.push_str(&format!("## {paper}: {title}\n\n![{name}]({name}.png)\n\n"));
        if name == "fig18-lumel" {
            md.push_str("| Mitsuba 3 | difference × 4 |\n| --- | --- |\n| ![Mitsuba](fig18-mitsuba.png) | ![difference](fig18-difference.png) |\n\n");
        }
        if name == "fig15-smoke" {
            md.push_str("The sprite sheet (8 × 8 frames):\n\n![sheet](fig15-sheet.png)\n\n");
        }
    }
    let path = g.dir.join("index.md");
    atomic::write(&path, md.as_bytes()).with_context(|| format!("{}: cannot write", path.display()))
}
