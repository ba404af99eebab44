//! lumel-atlas: lightmap UV (UV2) layout.
//!
//! Owns: turning a scene into draw batches whose vertices carry a lightmap UV (TEXCOORD_1),
//! and saying which triangle, and which point on it, each texel of each page stands for.
//! Depends on the scene model only; never on the baker or the renderer.

#![warn(missing_docs)]

mod cards;
pub mod chart_outline;
pub mod charts;
mod density;
mod error;
pub mod from_file;
pub mod grid;
pub mod layout;
mod settings;

pub use charts::ChartSettings;
pub use density::TexelDensity;
pub use error::AtlasError;
pub use from_file::Uv2Report;
pub use grid::{grid_cells_per_side, GridSettings};
pub use layout::{Atlas, Page, TexelSample};
pub use settings::{AtlasSettings, FromFileSettings, OnInvalid};

use lumel_scene::Scene;

/// Lays out the lightmap UVs of a scene's meshes; moving ones are set aside in
/// [`Atlas::moving`]; probe-lit ones ([`Scene::probe_lit`]) follow the batches with no page,
/// casting shadows only; shadow-casting billboards add caster-only cards at the end
/// ([`Atlas::shadow_cards`]).
pub fn layout(scene: &Scene, settings: &AtlasSettings) -> Result<Atlas, AtlasError> {
    check_finite(scene)?;
    let (moving, still): (Vec<_>, Vec<_>) =
        scene.meshes.iter().cloned().partition(|m| scene.motion_of(&m.name).is_some());
    let (probe_lit, still): (Vec<_>, Vec<_>) = still.into_iter().partition(|m| scene.is_probe_lit(&m.name));
    let fixed;
    let scene = if moving.is_empty() && probe_lit.is_empty() {
        scene
    } else {
        fixed = Scene { meshes: still, ..scene.clone() };
        &fixed
    };
    let mut atlas = match settings {
        AtlasSettings::Grid(g) => grid::layout(scene, g),
        AtlasSettings::Charts(c) => charts::layout(scene, c),
        AtlasSettings::FromFile(f) => from_file_or_fallback(scene, f),
    }?;
    atlas.moving = moving;
    for m in probe_lit {
        let m = unpaged(&mut atlas.scene.materials, m);
        atlas.scene.meshes.push(m);
    }
    let (cards, card_materials) = cards::shadow_cards(&atlas.scene);
    atlas.shadow_cards = cards.len();
    atlas.scene.meshes.extend(cards);
    atlas.scene.materials.extend(card_materials);
    Ok(atlas)
}

/// `mesh` on a material without a page: its own, or a copy of it when a batch's page took it.
pub fn unpaged(materials: &mut Vec<lumel_scene::Material>, mut mesh: lumel_scene::Mesh) -> lumel_scene::Mesh {
    if materials[mesh.material].lightmap.is_some() {
        let mut m = materials[mesh.material].clone();
        m.lightmap = None;
        materials.push(m);
        mesh.material = materials.len() - 1;
    }
    mesh
}

/// The file's own UV2, or the generated layout `on_invalid` names when it fails the check.
fn from_file_or_fallback(scene: &Scene, f: &FromFileSettings) -> Result<Atlas, AtlasError> {
    match (from_file::layout(scene, f), &f.on_invalid) {
        (Err(AtlasError::InvalidUv2(mut report)), OnInvalid::Fallback(generated)) => {
            let mut atlas = match generated.as_ref() {
                AtlasSettings::Grid(g) => grid::layout(scene, g)?,
                AtlasSettings::Charts(c) => charts::layout(scene, c)?,
                AtlasSettings::FromFile(_) => charts::layout(scene, &ChartSettings::default())?,
            };
            report.fell_back = true;
            atlas.uv2 = Some(*report);
            Ok(atlas)
        }
        (result, _) => result,
    }
}

/// Fails on the first NaN or infinite position or normal: a scene built in code has not been
/// through the importers' checks.
fn check_finite(scene: &Scene) -> Result<(), AtlasError> {
    for m in &scene.meshes {
        for (what, values) in [("position", &m.positions), ("normal", &m.normals)] {
            if let Some(vertex) = values.iter().position(|v| !v.is_finite()) {
                return Err(AtlasError::NonFinite { mesh: m.name.clone(), what, vertex });
            }
        }
    }
    Ok(())
}
