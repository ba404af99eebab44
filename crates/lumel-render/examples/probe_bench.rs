//! Frame cost of one dynamic reflection probe as a ratio to the same frame without it:
//! `cargo run --release -p lumel-render --example probe_bench -- [frames] [width height]`.
//! Scene: builtin:cornell, its short block a rough mirror (dynamic probe excludes it). Without
//! a probe the block is drawn by the plain shader.

use glam::Vec3;
use lumel_render::frame::OutputTarget;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{Material, Probe, Scene};
use std::time::Instant;

fn scene(probe: Option<(u32, u32)>) -> Scene {
    let mut s = lumel_scene::load("builtin:cornell").expect("builtin scene");
    s.materials.push(Material {
        name: "mirror".into(),
        reflectivity: 0.8,
        roughness: 0.2,
        ..Default::default()
    });
    let m = s.materials.len() - 1;
    s.meshes.iter_mut().filter(|b| b.name.starts_with("short_block")).for_each(|b| b.material = m);
    if let Some((size, faces_per_frame)) = probe {
        let p = Probe {
            position: Vec3::new(0.278, 0.274, 0.28),
            size,
            dynamic: true,
            faces_per_frame,
            exclude: Some("short_block".into()),
            ..Default::default()
        };
        s.probes.push(p);
    }
    s
}

/// Median frame time (ms, submit to GPU idle) over `frames` after 5 warm-up frames.
fn time(scene: &Scene, frames: usize, w: u32, h: u32) -> f64 {
    let mut r = Renderer::new(scene).expect("a GPU adapter");
    let tex = r.gpu().device.create_texture(&wgpu::TextureDescriptor {
        label: Some("bench"),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let view = tex.create_view(&Default::default());
    let output = OutputTarget { view: &view, format: wgpu::TextureFormat::Rgba8UnormSrgb };
    let camera = scene.cameras[0].clone();
    let opts = RenderOptions::default();
    let mut ms = Vec::new();
    for i in 0..frames + 5 {
        let t = Instant::now();
        r.render_to(&camera, &output, w, h, &opts).expect("frame");
        r.gpu().wait_idle().expect("idle");
        if i >= 5 {
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    ms.sort_by(f64::total_cmp);
    ms[ms.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frames = args.first().and_then(|s| s.parse().ok()).unwrap_or(30);
    let w = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(640);
    let h = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(480);
    let base = time(&scene(None), frames, w, h);
    println!("| probe | faces/frame | median frame ms | ratio |");
    println!("|---|---|---|---|");
    println!("| none | - | {base:.2} | 1.00 |");
    for size in [128, 256] {
        for faces in [6, 1] {
            let t = time(&scene(Some((size, faces))), frames, w, h);
            println!("| dynamic {size}² | {faces} | {t:.2} | {:.2} |", t / base);
        }
    }
    let again = time(&scene(None), frames, w, h);
    println!("| none (again) | - | {again:.2} | {:.2} |", again / base);
}
