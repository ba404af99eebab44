//! Opens the viewer on a small synthetic scene, renders a few frames, saves a screenshot
//! and quits: `cargo run -p lumel-viewer --example viewer_smoke -- out.png [frames]`.
//! Needs a display (e.g. `Xvfb :99 & DISPLAY=:99`).

use glam::{Vec2, Vec3};
use lumel_render::{auto_exposure, RenderOptions};
use lumel_scene::{Camera, Lightmap, LightmapFilter, LightmapRef, Material, Mesh, Scene};
use lumel_viewer::{run_viewer, ViewerOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "viewer_smoke.png".into());
    let frames = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);

    // A floor lit by a 8×8 gradient lightmap.
    let uv = vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
    let floor = Mesh {
        name: "floor".into(),
        material: 0,
        positions: vec![
            Vec3::new(-2.0, 0.0, 2.0),
            Vec3::new(2.0, 0.0, 2.0),
            Vec3::new(2.0, 0.0, -2.0),
            Vec3::new(-2.0, 0.0, -2.0),
        ],
        normals: vec![Vec3::Y; 4],
        uv0: uv.clone(),
        uv1: Some(uv),
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    };
    let mut lm = Lightmap::new(8, 8, LightmapFilter::Nearest);
    for y in 0..8 {
        for x in 0..8 {
            lm.texels[y * 8 + x] = [20.0 * x as f32 + 5.0, 10.0 * y as f32 + 5.0, 60.0];
        }
    }
    let scene = Scene {
        name: "viewer smoke".into(),
        meshes: vec![floor],
        materials: vec![Material {
            lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }),
            ..Default::default()
        }],
        lightmaps: vec![lm],
        cameras: vec![Camera::look_at("cam", Vec3::new(0.0, 2.5, 3.5), Vec3::ZERO, 0.9)],
        ..Default::default()
    };
    let opts = ViewerOptions {
        render: RenderOptions { exposure: auto_exposure(&scene), ..Default::default() },
        width: 320,
        height: 240,
        exit_after_frames: Some(frames),
        screenshot_on_exit: Some(out.into()),
        ..Default::default()
    };
    if let Err(e) = run_viewer(scene, opts) {
        eprintln!("viewer_smoke: {e}");
        std::process::exit(1);
    }
}
