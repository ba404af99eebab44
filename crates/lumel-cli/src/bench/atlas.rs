//! `lumel bench atlas`: chart layout of scenes merged into one object (utilisation and wall
//! time, with exports for the xatlas comparison).

use crate::steps;
use anyhow::{bail, Context, Result};
use clap::Args;
use glam::{Vec2, Vec3};
use lumel_atlas::layout::Ownership;
use lumel_atlas::{Atlas, AtlasSettings, ChartSettings};
use lumel_io::fs::atomic;
use lumel_io::LoadOptions;
use lumel_scene::{Material, Mesh, Scene};
use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Chart layout of scenes merged into one object (the triangles `--export-obj` writes):
/// charts, pages, page texels, covered texels, utilisation, layout wall and CPU time.
#[derive(Args)]
pub struct AtlasBench {
    /// Scenes (builtin:NAME or a file); default builtin:cornell and builtin:cloister.
    pub scenes: Vec<String>,
    /// More inputs (OBJ or glTF files), after the scenes.
    #[arg(long)]
    pub mesh: Vec<PathBuf>,
    /// World units per texel; default: the scene's area over 2^20 texels (as `lumel bake`).
    #[arg(long, value_parser = crate::args::numbers::positive)]
    pub texel_size: Option<f32>,
    /// Texels between the covered texels of two charts (at least 2).
    #[arg(long, default_value_t = 2)]
    pub padding: u32,
    #[arg(long, default_value_t = 2048, value_parser = crate::args::numbers::page_size)]
    pub max_page_size: u32,
    /// Layout runs per input; medians are reported (loading is not timed).
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// Lay the scene out as loaded (one batch per material) instead of as one object.
    #[arg(long)]
    pub keep_materials: bool,
    /// Write each input's triangles here as NAME.obj (world space, one object).
    #[arg(long)]
    pub export_obj: Option<PathBuf>,
    /// Write each input's layout here as NAME.lumel-uv.bin (see `write_uv`).
    #[arg(long)]
    pub export_uv: Option<PathBuf>,
    /// One JSON object per input on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Lays every input out and prints a row (or a JSON object) per input.
pub fn run(b: AtlasBench, load: &LoadOptions) -> Result<()> {
    let AtlasBench {
        scenes,
        mesh,
        texel_size,
        padding,
        max_page_size,
        runs,
        keep_materials,
        export_obj,
        export_uv,
        json,
    } = b;
    let mut inputs = if scenes.is_empty() {
        lumel_builtin::NAMES.iter().map(|n| format!("builtin:{n}")).collect()
    } else {
        scenes
    };
    inputs.extend(mesh.iter().map(|m| m.display().to_string()));
    // Every input is checked before the first (possibly long) layout runs.
    for m in &mesh {
        if !m.is_file() {
            bail!("{}: no such mesh file", m.display());
        }
    }
    if padding < 2 {
        bail!("--padding {padding}: chart layout needs at least 2 (a ring per side for bilinear taps)");
    }
    for dir in export_obj.iter().chain(&export_uv) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    }
    if !json {
        println!(
            "{:<28} {:>9} {:>9} {:>7} {:>6} {:>11} {:>11} {:>7} {:>9} {:>9}",
            "input",
            "triangles",
            "texel_m",
            "charts",
            "pages",
            "page_tex",
            "covered",
            "util",
            "median_s",
            "cpu_s"
        );
    }
    for spec in inputs {
        let r = bench_atlas(&spec, load, texel_size, padding, max_page_size, runs, keep_materials)?;
        let name = input_name(&spec);
        if let Some(dir) = &export_obj {
            let path = dir.join(format!("{name}.obj"));
            write_obj(&path, &r.scene, &name)?;
        }
        if let Some(dir) = &export_uv {
            write_uv(&dir.join(format!("{name}.lumel-uv.bin")), &r.atlas)?;
        }
        let a = &r.atlas;
        let page_texels: u64 = a.pages.iter().map(|p| p.texel_count() as u64).sum();
        if json {
            let j = serde_json::json!({
                "input": spec,
                "name": name,
                "triangles": r.scene.triangle_count(),
                "texel_size": r.texel_size,
                "padding": padding,
                "max_page_size": max_page_size,
                "keep_materials": keep_materials,
                "charts": a.charts,
                "pages": a.pages.len(),
                "page_sizes": a.pages.iter().map(|p| [p.width, p.height]).collect::<Vec<_>>(),
                "page_texels": page_texels,
                "covered_texels": a.covered_texels,
                "utilisation": a.utilisation(),
                "runs": r.seconds.len(),
                "seconds": r.seconds,
                "median_s": median(&r.seconds),
                "min_s": r.seconds.iter().copied().fold(f64::INFINITY, f64::min),
                "cpu_seconds": r.cpu_seconds,
                "median_cpu_s": r.cpu_seconds.as_deref().map(median),
                "threads": 1,
            });
            println!("{j}");
        } else {
            println!(
                "{:<28} {:>9} {:>9.5} {:>7} {:>6} {:>11} {:>11} {:>7.4} {:>9.3} {:>9.3}",
                spec,
                r.scene.triangle_count(),
                r.texel_size,
                a.charts,
                a.pages.len(),
                page_texels,
                a.covered_texels,
                a.utilisation(),
                median(&r.seconds),
                r.cpu_seconds.as_deref().map_or(f64::NAN, median)
            );
        }
        std::io::stdout().flush()?;
    }
    Ok(())
}

struct AtlasRun {
    /// What was laid out: the input merged into one object unless materials were kept.
    scene: Scene,
    texel_size: f32,
    atlas: Atlas,
    seconds: Vec<f64>,
    /// CPU time of the layout thread per run, where the OS tells it (Linux).
    cpu_seconds: Option<Vec<f64>>,
}

/// Loads `spec` (not timed), then lays it out `runs` times (the layout runs on one thread).
fn bench_atlas(
    spec: &str,
    load: &LoadOptions,
    texel_size: Option<f32>,
    padding: u32,
    max_page_size: u32,
    runs: usize,
    keep_materials: bool,
) -> Result<AtlasRun> {
    let loaded = steps::load(spec, load)?;
    let scene = if keep_materials { loaded } else { one_object(&loaded) };
    let defaults = ChartSettings::default();
    // The automatic texel size of `charts::layout`, computed here to report it.
    let area: f32 = scene
        .meshes
        .iter()
        .flat_map(|m| {
            m.indices.chunks_exact(3).map(|t| {
                let [a, b, c] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
        })
        .sum();
    // About 1 M texels whatever the mesh's size, so the figures stay comparable across meshes.
    let texel_size = texel_size.unwrap_or_else(|| (area / (1u32 << 20) as f32).sqrt().max(1e-6));
    let settings = AtlasSettings::Charts(ChartSettings {
        texel_size: Some(texel_size),
        padding,
        max_page_size,
        ..defaults
    });
    let mut seconds = Vec::new();
    let mut cpu_seconds = Some(Vec::new());
    let mut atlas = None;
    for _ in 0..runs.max(1) {
        let (t0, c0) = (Instant::now(), thread_cpu_seconds());
        let a = lumel_atlas::layout(&scene, &settings)
            .map_err(steps::atlas_error)
            .with_context(|| spec.to_string())?;
        seconds.push(t0.elapsed().as_secs_f64());
        cpu_seconds = match (cpu_seconds, c0, thread_cpu_seconds()) {
            (Some(mut v), Some(c0), Some(c1)) => {
                v.push(c1 - c0);
                Some(v)
            }
            _ => None,
        };
        atlas = Some(a);
    }
    let atlas = atlas.context("no layout run")?;
    Ok(AtlasRun { scene, texel_size, atlas, seconds, cpu_seconds })
}

/// CPU time this thread has run, from the first field of /proc/thread-self/schedstat (ns);
/// `None` elsewhere. On a shared machine it is steadier than wall time.
fn thread_cpu_seconds() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<u64>().ok()? as f64 * 1e-9)
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// `builtin:cornell` → `cornell`, `dir/statue.obj` → `statue`.
fn input_name(spec: &str) -> String {
    match spec.strip_prefix("builtin:") {
        Some(n) => n.to_string(),
        None => Path::new(spec).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or(spec.into()),
    }
}

/// The scene's triangles as one mesh of one material, each distinct position once (so the
/// OBJ written from it, read back by lumel or by xatlas, has the same vertices and triangles).
fn one_object(scene: &Scene) -> Scene {
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits); // + 0 folds −0 into 0
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut mesh = Mesh { name: scene.name.clone(), material: 0, ..Default::default() };
    for m in &scene.meshes {
        for &i in &m.indices {
            let p = m.positions[i as usize];
            let next = ids.len() as u32;
            let id = *ids.entry(key(p)).or_insert_with(|| {
                mesh.positions.push(p);
                next
            });
            mesh.indices.push(id);
        }
    }
    // Shading normals (area-weighted) and zero base UVs: the layout reads neither.
    let mut normals = vec![Vec3::ZERO; mesh.positions.len()];
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
        let n = (b - a).cross(c - a);
        for &v in t {
            normals[v as usize] += n;
        }
    }
    mesh.normals = normals.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Z)).collect();
    mesh.uv0 = vec![Vec2::ZERO; mesh.positions.len()];
    Scene {
        name: scene.name.clone(),
        meshes: vec![mesh],
        materials: vec![Material { name: "bench".into(), ..Default::default() }],
        ..Default::default()
    }
}

/// Writes the scene's triangles as one OBJ object; f32 `Display` is the shortest text that
/// parses back to the same f32.
fn write_obj(path: &Path, scene: &Scene, name: &str) -> Result<()> {
    let mut text = format!("# lumel bench atlas: {} triangles\no {name}\n", scene.triangle_count());
    let mut base = 1;
    for m in &scene.meshes {
        for p in &m.positions {
            text.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
        }
        for t in m.indices.chunks_exact(3) {
            text.push_str(&format!("f {} {} {}\n", t[0] + base, t[1] + base, t[2] + base));
        }
        base += m.positions.len() as u32;
    }
    atomic::write(path, text.as_bytes()).with_context(|| format!("{}: cannot write", path.display()))
}

/// Writes the layout's triangle footprints for an independent count of covered texels.
/// Little-endian: u32 page count; per page u32 width, u32 height, u32 triangle count, then per
/// triangle u32 chart (index within the page) and its corners as 6 f32 texel coordinates.
fn write_uv(path: &Path, atlas: &Atlas) -> Result<()> {
    let mut b: Vec<u8> = Vec::new();
    b.extend((atlas.pages.len() as u32).to_le_bytes());
    for p in &atlas.pages {
        let chart: Vec<u32> = match &p.ownership {
            Ownership::Raster { chart, .. } => chart.clone(),
            Ownership::Grid { .. } => (0..p.footprints.len() as u32).collect(),
        };
        for v in [p.width, p.height, p.footprints.len() as u32] {
            b.extend(v.to_le_bytes());
        }
        for (t, c) in p.footprints.iter().zip(chart) {
            b.extend(c.to_le_bytes());
            for v in t {
                b.extend(v.x.to_le_bytes());
                b.extend(v.y.to_le_bytes());
            }
        }
    }
    atomic::write(path, &b).with_context(|| format!("{}: cannot write", path.display()))
}
