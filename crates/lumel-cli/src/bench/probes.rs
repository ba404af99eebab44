//! `lumel bench probes`: the frame cost of one reflection probe, as a ratio to the same frame
//! without it, measured in one run. The scene's object `--object` becomes a rough mirror read
//! from a probe at its centre that excludes it; without a probe it is drawn by the plain
//! shader.

use crate::steps;
use anyhow::{bail, Context, Result};
use lumel_render::frame_timing::frame_times;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{Material, Probe, Scene};

/// What one row measures.
#[derive(Clone, Copy)]
enum Setup {
    None,
    Static(u32),
    Dynamic {
        size: u32,
        faces: u32,
    },
    /// An on-change probe, and whether the object moves every frame.
    OnChange {
        size: u32,
        moving: bool,
    },
}

impl Setup {
    fn label(self) -> String {
        match self {
            Setup::None => "no probe".into(),
            Setup::Static(s) => format!("static {s}²"),
            Setup::Dynamic { size, faces } => format!("dynamic {size}², {faces} face(s)/frame"),
            Setup::OnChange { size, moving: false } => format!("on change {size}², nothing moves"),
            Setup::OnChange { size, moving: true } => format!("on change {size}², object moves"),
        }
    }
}

pub struct ProbeBench {
    pub scene: String,
    pub object: String,
    pub frames: usize,
    pub width: u32,
    pub height: u32,
}

fn with_probe(base: &Scene, object: &str, setup: Setup) -> Result<Scene> {
    let mut s = base.clone();
    s.materials.push(Material {
        name: "bench mirror".into(),
        reflectivity: 0.8,
        roughness: 0.2,
        ..Default::default()
    });
    let mirror = s.materials.len() - 1;
    let mut bounds = (glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY);
    for m in s.meshes.iter_mut().filter(|m| m.name == object) {
        m.material = mirror;
        for p in &m.positions {
            bounds = (bounds.0.min(*p), bounds.1.max(*p));
        }
    }
    if bounds.0.x > bounds.1.x {
        bail!("{}: no mesh named '{object}' (see `lumel info`)", base.name);
    }
    let probe = |size, dynamic, faces_per_frame, on_change| Probe {
        name: "bench".into(),
        position: (bounds.0 + bounds.1) * 0.5,
        size,
        dynamic,
        faces_per_frame,
        on_change,
        exclude: Some(object.into()),
        ..Default::default()
    };
    match setup {
        Setup::None => {}
        Setup::Static(size) => s.probes.push(probe(size, false, 6, false)),
        Setup::Dynamic { size, faces } => s.probes.push(probe(size, true, faces, false)),
        Setup::OnChange { size, .. } => s.probes.push(probe(size, true, 6, true)),
    }
    Ok(s)
}

/// Median frame milliseconds of `setup`.
fn median_ms(base: &Scene, b: &ProbeBench, setup: Setup) -> Result<f64> {
    let scene = with_probe(base, &b.object, setup)?;
    let camera = scene.cameras.first().cloned().context("the scene has no camera")?;
    let mut r = Renderer::new(&scene)?;
    // Batches are the meshes with triangles, in order.
    let batches: Vec<_> = scene.meshes.iter().filter(|m| m.indices.len() >= 3).collect();
    let batch = batches.iter().position(|m| m.name == b.object);
    let moving = matches!(setup, Setup::OnChange { moving: true, .. });
    let opts = RenderOptions::default();
    let mut ms = frame_times(&mut r, &camera, (b.width, b.height), &opts, 5, b.frames, |r, i| {
        if let (true, Some(bi)) = (moving, batch) {
            // A millimetre's shuffle: enough to mark the scene changed.
            let mut m = batches[bi].clone();
            let dy = if i % 2 == 0 { 1e-3 } else { 0.0 };
            m.positions.iter_mut().for_each(|p| p.y += dy);
            r.update_mesh(bi, &m)?;
        }
        Ok(())
    })?;
    ms.sort_by(f64::total_cmp);
    Ok(ms[ms.len() / 2])
}

pub fn run(b: &ProbeBench, load: &lumel_io::LoadOptions) -> Result<()> {
    if b.frames == 0 || b.width == 0 || b.height == 0 {
        bail!("--frames, --width and --height must be at least 1");
    }
    let base = steps::load(&b.scene, load)?;
    println!(
        "{} ({}), {}×{}, median of {} frames after 5 warm-up",
        b.scene, b.object, b.width, b.height, b.frames
    );
    println!("| probe | median frame ms | ratio |");
    println!("|---|---|---|");
    let none = median_ms(&base, b, Setup::None)?;
    println!("| {} | {none:.2} | 1.00 |", Setup::None.label());
    let mut rows = vec![Setup::Static(256)];
    for size in [128, 256] {
        for faces in [6, 1] {
            rows.push(Setup::Dynamic { size, faces });
        }
    }
    rows.extend([Setup::OnChange { size: 256, moving: false }, Setup::OnChange { size: 256, moving: true }]);
    for setup in rows {
        let t = median_ms(&base, b, setup)?;
        println!("| {} | {t:.2} | {:.2} |", setup.label(), t / none);
    }
    let again = median_ms(&base, b, Setup::None)?;
    println!("| {} (again) | {again:.2} | {:.2} |", Setup::None.label(), again / none);
    Ok(())
}
