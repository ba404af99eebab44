//! lumel-builtin: built-in scenes generated in code (nothing is downloaded): `cornell` (the published
//! Cornell Box) and `cloister` (a stone arcade with procedural textures), by day and by night;
//! `city-N` (a procedural city of about N triangles, [`city`]) for scale tests.

#![warn(missing_docs)]

pub mod billboards;
pub mod city;
pub mod cloister;
pub mod cornell;
pub mod flipbooks;
pub mod procedural;
pub mod reflectors;
pub mod shapes;
pub mod weathering;

use lumel_scene::Scene;

/// The names [`load`] knows besides `city-N`.
pub const NAMES: &[&str] = &["cornell", "cornell-points", "cloister", "cloister-night"];

/// A name that is not a built-in scene.
#[derive(Debug, thiserror::Error)]
#[error("unknown built-in scene '{name}' (available: {available})")]
pub struct UnknownBuiltin {
    /// The name asked for.
    pub name: String,
    /// The names there are.
    pub available: String,
}

/// The built-in scene `name` (one of [`NAMES`] or `city-N`), with MikkTSpace tangents on its
/// normal-mapped meshes.
///
/// ```
/// let scene = lumel_builtin::load("cornell").unwrap();
/// assert_eq!(scene.name, "cornell");
/// assert!(lumel_builtin::load("nowhere").is_err());
/// ```
pub fn load(name: &str) -> Result<Scene, UnknownBuiltin> {
    let mut scene = scene(name)?;
    // As for imported files: normal-mapped meshes get MikkTSpace tangents.
    lumel_scene::tangents::generate_missing(&mut scene);
    Ok(scene)
}

fn scene(name: &str) -> Result<Scene, UnknownBuiltin> {
    match name {
        "cornell" => Ok(cornell::scene(cornell::DEFAULT_GRID)),
        // The paper's way of lighting it: 4×4 point lights under the opening.
        "cornell-points" => Ok(cornell::scene(4)),
        "cloister" => Ok(cloister::scene()),
        "cloister-night" => Ok(cloister::night()),
        "city" => Ok(city::scene(city::DEFAULT_TRIANGLES)),
        _ => match name.strip_prefix("city-").and_then(city::parse_size) {
            Some(n) => Ok(city::scene(n)),
            None => Err(UnknownBuiltin {
                name: name.to_string(),
                available: format!("{}, city-N", NAMES.join(", ")),
            }),
        },
    }
}
