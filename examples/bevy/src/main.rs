//! Loads a lumel .glb in Bevy with its baked light: Bevy's own glTF loader spawns the scene (the
//! user's nodes, meshes with `ATTRIBUTE_UV_1`, cameras), and each mesh whose material names a
//! lumel page gets Bevy's `Lightmap` component.
//!
//! What lumel writes for it, per material (`GltfMaterialExtras`): `lumel_lightmap_hdr`, the
//! page's HDR file beside the .glb (bake with `--lightmap-encoding exr` for an EXR Bevy's `exr`
//! feature reads), and `lumel_lightmap_scale`, the material's multiplier on it. A page texel is
//! irradiance E in lux and the mesh's UV_1 already spans the whole page, so `uv_rect` is the
//! unit square; Bevy adds `lightmap × lightmap_exposure × diffuse colour` to the indirect
//! light, so `lightmap_exposure = scale / π` makes it the Lambertian radiance ρ·E/π that
//! `lumel render` draws. The camera gets Khronos PBR Neutral and the exposure `lumel render
//! --exposure` takes (Bevy's multiplier is 2^−EV100 / 1.2).
//!
//! ```text
//! cargo run --release -- out.glb [--exposure X] [--size WxH] [--screenshot shot.png]
//! ```

use bevy::asset::AssetPlugin;
use bevy::camera::Exposure;
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::gltf::GltfMaterialExtras;
use bevy::light::GlobalAmbientLight;
use bevy::pbr::Lightmap;
use bevy::prelude::*;
use bevy::render::view::screenshot::{save_to_disk, Screenshot};
use bevy::window::WindowResolution;
use std::path::{Path, PathBuf};

/// The command line.
#[derive(Resource, Clone)]
struct Args {
    glb: PathBuf,
    exposure: f32,
    size: (u32, u32),
    screenshot: Option<PathBuf>,
}

fn args() -> Result<Args, String> {
    let mut it = std::env::args().skip(1);
    let mut a = Args { glb: PathBuf::new(), exposure: 1.0, size: (640, 360), screenshot: None };
    while let Some(arg) = it.next() {
        let mut value = |name: &str| it.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--exposure" => {
                a.exposure = value("--exposure")?.parse().map_err(|e| format!("--exposure: {e}"))?
            }
            "--size" => {
                let v = value("--size")?;
                let (w, h) = v.split_once('x').ok_or("--size is WxH")?;
                a.size = (w.parse().map_err(|_| "--size is WxH")?, h.parse().map_err(|_| "--size is WxH")?);
            }
            "--screenshot" => a.screenshot = Some(value("--screenshot")?.into()),
            _ if a.glb.as_os_str().is_empty() => a.glb = arg.into(),
            _ => return Err(format!("unexpected argument {arg}")),
        }
    }
    if a.glb.as_os_str().is_empty() || !a.exposure.is_finite() || a.exposure <= 0.0 {
        return Err(
            "usage: lumel-bevy-example out.glb [--exposure X] [--size WxH] [--screenshot shot.png]".into()
        );
    }
    Ok(a)
}

fn main() {
    let args = match args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    // Assets are read from the .glb's folder, where lumel writes the pages.
    let folder = args.glb.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let folder = folder.canonicalize().unwrap_or_else(|_| folder.to_path_buf());
    let window = Window {
        title: "lumel in Bevy".into(),
        resolution: WindowResolution::new(args.size.0, args.size.1),
        ..default()
    };
    App::new()
        .add_plugins(
            DefaultPlugins
                .set(AssetPlugin { file_path: folder.to_string_lossy().into_owned(), ..default() })
                .set(WindowPlugin { primary_window: Some(window), ..default() }),
        )
        // Only the baked light: no ambient term on top of it.
        .insert_resource(GlobalAmbientLight::NONE)
        .insert_resource(ClearColor(Color::linear_rgb(0.18, 0.26, 0.42)))
        .insert_resource(args)
        .add_systems(Startup, load)
        .add_systems(Update, (attach_lightmaps, set_up_cameras, screenshot))
        .run();
}

fn load(mut commands: Commands, assets: Res<AssetServer>, args: Res<Args>) {
    let name = args.glb.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    commands.spawn(WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(name))));
}

/// Gives each mesh whose material names a lumel page (`extras.lumel_lightmap_hdr`) its
/// `Lightmap`, and the material the exposure that makes the page's lux a Lambertian radiance.
fn attach_lightmaps(
    mut commands: Commands,
    assets: Res<AssetServer>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    added: Query<(Entity, &GltfMaterialExtras, &MeshMaterial3d<StandardMaterial>), Added<GltfMaterialExtras>>,
) {
    for (entity, extras, material) in &added {
        let Ok(extras) = serde_json::from_str::<serde_json::Value>(&extras.value) else { continue };
        let Some(uri) = extras["lumel_lightmap_hdr"].as_str() else { continue };
        let scale = extras["lumel_lightmap_scale"].as_f64().unwrap_or(1.0) as f32;
        if let Some(mut m) = materials.get_mut(&material.0) {
            m.lightmap_exposure = scale / std::f32::consts::PI;
        }
        commands.entity(entity).insert(Lightmap {
            image: assets.load(percent_decode(uri)),
            uv_rect: Rect::new(0.0, 0.0, 1.0, 1.0),
            bicubic_sampling: false,
        });
    }
}

/// The file's cameras with lumel's tone map and exposure.
fn set_up_cameras(mut commands: Commands, args: Res<Args>, cameras: Query<Entity, Added<Camera3d>>) {
    for camera in &cameras {
        let ev100 = -(1.2 * args.exposure).log2();
        commands.entity(camera).insert((Tonemapping::KhronosPbrNeutral, Exposure { ev100 }));
    }
}

/// With --screenshot: once every asset is in and a few frames are drawn, saves the window and
/// quits.
fn screenshot(
    mut commands: Commands,
    args: Res<Args>,
    assets: Res<AssetServer>,
    lightmaps: Query<&Lightmap>,
    mut frames: Local<u32>,
) {
    let Some(path) = &args.screenshot else { return };
    let loaded =
        !lightmaps.is_empty() && lightmaps.iter().all(|l| assets.is_loaded_with_dependencies(&l.image));
    if !loaded {
        return;
    }
    *frames += 1;
    if *frames == 10 {
        let path = path.clone();
        commands.spawn(Screenshot::primary_window()).observe(save_to_disk(path.clone())).observe(
            move |_: On<bevy::render::view::screenshot::ScreenshotCaptured>,
                  mut exit: MessageWriter<AppExit>| {
                println!("wrote {}", path.display());
                exit.write(AppExit::Success);
            },
        );
    }
}

/// A URI's %XX escapes decoded (lumel writes its page names with RFC 3986 escapes).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        match (b[i], b.get(i + 1).copied().and_then(hex), b.get(i + 2).copied().and_then(hex)) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, _, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}
