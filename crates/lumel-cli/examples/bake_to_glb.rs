//! lumel as a library: load a scene, bake it, write the .glb. The program of the README's
//! "lumel as a library": `cargo run --release -p lumel-cli --example bake_to_glb [SCENE] [OUT]`.

use lumel_bake::{BakeSettings, Baker, Resources};
use lumel_io::gltf::export::{write_glb_with, ExportOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| "builtin:cornell".into());
    let out =
        args.next().map(std::path::PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("cornell.glb"));
    let scene = lumel_io::load(&spec)?; // or "room.glb", "scene.obj", "lumel.toml"
    let baked = Baker::new(BakeSettings::default()) // 2 bounces, denoised, charts
        .with_resources(Resources { threads: Some(2), ..Default::default() })
        .bake(&scene)?;
    println!("{} pages, {} rays", baked.report.pages, baked.report.rays);
    write_glb_with(&baked.scene, &out, &ExportOptions::default())?;
    println!("wrote {}", out.display());
    Ok(())
}
