//! Built-in scenes generated in code (nothing is downloaded): `cornell` (the published
//! Cornell Box) and `cloister` (a stone arcade with procedural textures), by day and by night;
//! `city-N` (a procedural city of about N triangles, [`city`]) for scale tests.

pub mod billboards;
pub mod city;
pub mod cloister;
pub mod cornell;
pub mod flipbooks;
pub mod procedural;
pub mod reflectors;
pub mod shapes;
pub mod weathering;

use crate::{Result, Scene, SceneError};

pub const NAMES: &[&str] = &["cornell", "cornell-points", "cloister", "cloister-night"];

pub fn load(name: &str) -> Result<Scene> {
    let mut scene = scene(name)?;
    // As for imported files: normal-mapped meshes get MikkTSpace tangents.
    crate::tangents::generate_missing(&mut scene);
    Ok(scene)
}

fn scene(name: &str) -> Result<Scene> {
    match name {
        "cornell" => Ok(cornell::scene(cornell::DEFAULT_GRID)),
        // The paper's way of lighting it: 4×4 point lights under the opening.
        "cornell-points" => Ok(cornell::scene(4)),
        "cloister" => Ok(cloister::scene()),
        "cloister-night" => Ok(cloister::night()),
        "city" => Ok(city::scene(city::DEFAULT_TRIANGLES)),
        _ => match name.strip_prefix("city-").and_then(city::parse_size) {
            Some(n) => Ok(city::scene(n)),
            None => {
                Err(SceneError::UnknownBuiltin(name.to_string(), format!("{}, city-N", NAMES.join(", "))))
            }
        },
    }
}
