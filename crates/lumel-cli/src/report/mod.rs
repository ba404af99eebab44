//! `lumel bake --report DIR`: an HTML page of the bake (pages as baked, their charts, a
//! texel-density heat map, stage timings, settings) with its images and a `report.json`
//! beside it. Everything is written into a staging folder first and moved into place at the
//! end, so a failed bake leaves no report behind.

mod images;

use crate::BakeArgs;
use anyhow::{bail, Context, Result};
use images::Density;
use lumel_bake::Baked;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The report's staging folder: beside `DIR` when it does not exist yet (renamed to it at the
/// end), inside it when it does (its files moved up at the end, `index.html` last). Removed
/// when dropped unfinished.
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
    into_existing: bool,
    done: bool,
}

impl Staging {
    /// Checks `target` and creates the staging folder, before any work is done.
    pub fn create(target: &Path) -> Result<Self> {
        let shown = target.display();
        if target.exists() && !target.is_dir() {
            bail!("--report {shown}: is a file; expected a folder (existing or to be created)");
        }
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned());
        let Some(name) = name.filter(|n| n != "..") else {
            bail!("--report {shown}: expected a folder name");
        };
        let parent = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !parent.is_dir() {
            bail!("--report {shown}: folder {} does not exist", parent.display());
        }
        let pid = std::process::id();
        let into_existing = target.is_dir();
        let dir = match into_existing {
            true => target.join(format!(".lumel-report.{pid}.tmp")),
            false => parent.join(format!(".{name}.{pid}.tmp")),
        };
        std::fs::create_dir(&dir).with_context(|| format!("--report {shown}: cannot write there"))?;
        Ok(Self { target: target.to_path_buf(), dir, into_existing, done: false })
    }

    fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.dir.join(name);
        std::fs::write(&path, bytes).with_context(|| format!("{}: cannot write", path.display()))
    }

    /// Moves the staged files into place.
    fn commit(mut self) -> Result<()> {
        let shown = self.target.display().to_string();
        if self.into_existing {
            let mut names: Vec<_> = std::fs::read_dir(&self.dir)?
                .map(|e| e.map(|e| e.file_name()))
                .collect::<Result<_, _>>()
                .with_context(|| format!("{}: cannot read", self.dir.display()))?;
            // The page last, so that it only ever names images already in place.
            names.sort_by_key(|n| n == "index.html");
            for n in names {
                std::fs::rename(self.dir.join(&n), self.target.join(&n))
                    .with_context(|| format!("{shown}: cannot move {} into place", n.to_string_lossy()))?;
            }
            std::fs::remove_dir(&self.dir)
                .with_context(|| format!("{}: cannot remove", self.dir.display()))?;
        } else {
            std::fs::rename(&self.dir, &self.target).with_context(|| format!("{shown}: cannot create"))?;
        }
        self.done = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Wall times of the stages of `lumel bake`, measured one after the other.
pub struct Clock {
    start: Instant,
    stages: Vec<(String, f64)>,
}

/// The stages and the whole run's wall time (from loading to the end of the export).
pub struct Timings {
    pub stages: Vec<(String, f64)>,
    pub total: f64,
}

impl Clock {
    pub fn start() -> Self {
        Self { start: Instant::now(), stages: Vec::new() }
    }

    /// Runs and times `f` as stage `name`.
    pub fn stage<T, E>(&mut self, name: &str, f: impl FnOnce() -> Result<T, E>) -> Result<T, E> {
        let t = Instant::now();
        let out = f();
        self.stages.push((name.to_string(), t.elapsed().as_secs_f64()));
        out
    }

    /// The layout and the stages the baker measured.
    pub fn bake(&mut self, b: &Baked) {
        let r = &b.report;
        self.stages.push(("layout".into(), b.layout_seconds));
        self.stages.push(("BVH build".into(), r.bvh_seconds));
        for (k, s) in r.pass_seconds.iter().enumerate() {
            let name = match k {
                0 => "direct light (with AO and inside-geometry probes)".to_string(),
                k => format!("bounce {k}"),
            };
            self.stages.push((name, *s));
        }
        if r.denoise_seconds > 0.0 {
            self.stages.push(("denoise".into(), r.denoise_seconds));
        }
        self.stages.push(("seam stitching".into(), r.seam_seconds));
    }

    pub fn finish(self) -> Timings {
        Timings { total: self.start.elapsed().as_secs_f64(), stages: self.stages }
    }
}

fn page_image(i: usize) -> String {
    format!("page-{i}.png")
}
fn outlines_image(i: usize) -> String {
    format!("page-{i}-outlines.png")
}
fn charts_image(i: usize) -> String {
    format!("page-{i}-charts.png")
}
fn density_image(i: usize) -> String {
    format!("page-{i}-density.png")
}

/// Writes each page's four images into the staging folder.
pub fn write_images(s: &Staging, b: &Baked) -> Result<()> {
    for (i, (page, lm)) in b.atlas.pages.iter().zip(&b.scene.lightmaps).enumerate() {
        let preview = lumel_io::codec::hdr::tonemap_rgb8(lm).context("a page without texels")?;
        s.write(
            &page_image(i),
            &images::png(preview.width(), preview.height(), |x, y| preview.get_pixel(x, y).0)?,
        )?;
        s.write(&outlines_image(i), &images::outlines_png(&b.scene, i, &preview)?)?;
        s.write(&charts_image(i), &images::charts_png(page)?)?;
        let density = Density::of(&b.atlas, i);
        s.write(&density_image(i), &images::density_png(page, &density)?)?;
    }
    Ok(())
}

/// Every flag of the bake as `(--flag, value)`, as used (after a manifest's `[bake]` keys).
fn settings(a: &BakeArgs, threads: usize) -> Result<Vec<(String, String)>> {
    let path = |p: &Option<PathBuf>| p.as_ref().map_or("(none)".to_string(), |p| p.display().to_string());
    let mut out = vec![
        ("scene".to_string(), a.scene.clone()),
        ("--output".into(), a.output.display().to_string()),
        ("--report".into(), path(&a.report)),
        ("--dump-atlas".into(), path(&a.dump_atlas)),
        ("--json".into(), a.json.to_string()),
    ];
    let options = serde_json::to_value(&a.bake)?;
    for (k, v) in options.as_object().into_iter().flatten() {
        let v = match v {
            serde_json::Value::Null => "(default)".to_string(),
            serde_json::Value::String(s) => s.clone(),
            // The options' fractional numbers are f32: shown as given, not widened.
            serde_json::Value::Number(n) if n.as_u64().is_none() => {
                n.as_f64().map_or(n.to_string(), |f| (f as f32).to_string())
            }
            other => other.to_string(),
        };
        out.push((format!("--{k}"), v));
    }
    let t = a.bake.threads.map_or(format!("all cores ({threads})"), |n| n.to_string());
    out.push(("--threads".into(), t));
    out.push(("--quiet".into(), a.bake.quiet.to_string()));
    Ok(out)
}

/// Writes `report.json` and `index.html`, then moves the report into place.
pub fn finish(s: Staging, a: &BakeArgs, b: &Baked, t: &Timings) -> Result<()> {
    let r = &b.report;
    let settings = settings(a, r.threads)?;
    let densities: Vec<Density> = (0..b.atlas.pages.len()).map(|i| Density::of(&b.atlas, i)).collect();
    let pages: Vec<_> = b
        .atlas
        .pages
        .iter()
        .zip(&densities)
        .enumerate()
        .map(|(i, (p, d))| {
            json!({
                "width": p.width, "height": p.height, "batch": p.batch,
                "image": page_image(i), "outlines_image": outlines_image(i),
                "charts_image": charts_image(i), "density_image": density_image(i),
                "charts": images::chart_count(p),
                "density": d.stats().map(|(min, median, max)| json!({
                    "against": d.against(), "min": min, "median": median, "max": max })),
            })
        })
        .collect();
    let stages: Vec<_> = t.stages.iter().map(|(n, s)| json!({ "name": n, "seconds": s })).collect();
    let doc = json!({
        "scene": a.scene,
        "settings": settings.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
        "charts": b.atlas.charts,
        "utilisation": b.atlas.utilisation(),
        "bake": r,
        "stages": stages,
        "total_seconds": t.total,
        "pages": pages,
    });
    s.write("report.json", serde_json::to_string_pretty(&doc)?.as_bytes())?;
    s.write("index.html", html(a, b, &settings, &densities, t)?.as_bytes())?;
    s.commit()
}

/// The report page: `index.html` beside this file, a Jinja template (minijinja), escaped as
/// HTML.
const TEMPLATE: &str = include_str!("index.html");

/// A page's entry in the template.
#[derive(serde::Serialize)]
struct PageView {
    index: usize,
    width: u32,
    height: u32,
    charts: usize,
    batch: usize,
    batch_name: String,
    shown_width: u32,
    outlines: String,
    plain: String,
    charts_image: String,
    density_image: String,
    density: String,
}

/// What the template shows.
#[derive(serde::Serialize)]
struct ReportView<'a> {
    scene: &'a str,
    facts: &'a [(&'a str, String)],
    stages: Vec<StageView>,
    other: String,
    total: String,
    settings: &'a [(String, String)],
    ramp: String,
    pages: Vec<PageView>,
}

/// A timed stage in the template.
#[derive(serde::Serialize)]
struct StageView {
    name: String,
    seconds: String,
    share: String,
}

fn html(
    a: &BakeArgs,
    b: &Baked,
    settings: &[(String, String)],
    densities: &[Density],
    t: &Timings,
) -> Result<String> {
    let r = &b.report;
    let targets: Vec<f32> = b.atlas.pages.iter().flat_map(|p| p.target_texel_size.iter().copied()).collect();
    let target = match (targets.iter().copied().reduce(f32::min), targets.iter().copied().reduce(f32::max)) {
        (Some(lo), Some(hi)) if lo == hi => format!("{lo:.4} m"),
        (Some(lo), Some(hi)) => format!("{lo:.4}–{hi:.4} m"),
        _ => "none (grid cells or the file's lightmap size)".to_string(),
    };
    let facts = [
        ("triangles", format!("{} ({} degenerate skipped)", r.triangles, r.degenerate_triangles)),
        ("batches", r.batches.to_string()),
        ("pages", r.pages.to_string()),
        ("charts", b.atlas.charts.to_string()),
        ("texels", format!("{} ({} owned by a triangle)", r.texels, r.baked_texels)),
        ("utilisation", format!("{:.1} % of page texels covered", 100.0 * b.atlas.utilisation())),
        ("target texel size", target),
        ("rays", r.rays.to_string()),
        ("samples", r.samples.to_string()),
        ("vertices", format!("{} → {}", r.vertices_in, r.vertices_out)),
        ("tiles, threads", format!("{}, {}", r.tiles, r.threads)),
        ("seam edges stitched", r.seam_edges.to_string()),
    ];
    let total = t.total.max(1e-9);
    let stages: Vec<StageView> = t
        .stages
        .iter()
        .map(|(name, s)| StageView {
            name: name.clone(),
            seconds: format!("{s:.3}"),
            share: format!("{:.1}", 100.0 * s / total),
        })
        .collect();
    let other = (t.total - t.stages.iter().map(|(_, s)| s).sum::<f64>()).max(0.0);
    let pages: Vec<PageView> = b
        .atlas
        .pages
        .iter()
        .zip(densities)
        .enumerate()
        .map(|(i, (p, d))| PageView {
            index: i,
            width: p.width,
            height: p.height,
            charts: images::chart_count(p),
            batch: p.batch,
            batch_name: b.atlas.scene.meshes.get(p.batch).map_or("", |m| m.name.as_str()).to_string(),
            shown_width: (p.width * (512 / p.width.max(1)).max(1)).min(512),
            outlines: outlines_image(i),
            plain: page_image(i),
            charts_image: charts_image(i),
            density_image: density_image(i),
            density: match d.stats() {
                Some((min, med, max)) => {
                    format!("texel size ÷ {}: min {min:.3}, median {med:.3}, max {max:.3}", d.against())
                }
                None => "no triangle with area".to_string(),
            },
        })
        .collect();
    let ramp: Vec<String> = images::DENSITY_STOPS
        .iter()
        .map(|(t, [r, g, b])| format!("rgb({r},{g},{b}) {:.0}%", 50.0 * (t + 1.0)))
        .collect();
    let mut env = minijinja::Environment::new();
    env.add_template("index.html", TEMPLATE).context("the report template")?;
    let view = ReportView {
        scene: &a.scene,
        facts: &facts,
        stages,
        other: format!("{other:.3}"),
        total: format!("{:.3}", t.total),
        settings,
        ramp: ramp.join(","),
        pages,
    };
    let page = env.get_template("index.html")?.render(minijinja::value::Serde(&view));
    Ok(page.context("the report page")? + "\n")
}
