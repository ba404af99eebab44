//! lumel-atlas: lightmap UV (UV2) layout.
//!
//! Owns: turning a scene into draw batches whose vertices carry a lightmap UV (TEXCOORD_1),
//! and saying which triangle, and which point on it, each texel of each page stands for.
//! Depends on the scene model only; never on the baker or the renderer.

mod cards;
pub mod chart_outline;
pub mod charts;
pub mod from_file;
pub mod grid;
pub mod layout;

pub use charts::ChartSettings;
pub use from_file::{FromFileSettings, OnInvalid, Uv2Report};
pub use grid::{grid_cells_per_side, GridSettings};
pub use layout::{Atlas, Page, TexelSample};

use lumel_scene::Scene;

/// Which layout to build.
#[derive(Clone, Debug)]
pub enum AtlasSettings {
    /// The paper's G.L: one cell per triangle in a power-of-two grid, one page per batch.
    Grid(GridSettings),
    /// Charts of bounded normal deviation, flattened and packed by shape; bilinear.
    Charts(ChartSettings),
    /// The file's own lightmap UV (TEXCOORD_1), checked and kept; bilinear.
    FromFile(FromFileSettings),
}

impl Default for AtlasSettings {
    fn default() -> Self {
        AtlasSettings::Charts(ChartSettings::default())
    }
}

/// Lays out the lightmap UVs of a scene's meshes; moving ones are set aside in
/// [`Atlas::moving`]; shadow-casting billboards add caster-only cards at the end
/// ([`Atlas::shadow_cards`]).
pub fn layout(scene: &Scene, settings: &AtlasSettings) -> Result<Atlas, AtlasError> {
    check_finite(scene)?;
    let (moving, still): (Vec<_>, Vec<_>) =
        scene.meshes.iter().cloned().partition(|m| scene.motion_of(&m.name).is_some());
    let fixed;
    let scene = if moving.is_empty() {
        scene
    } else {
        fixed = Scene { meshes: still, ..scene.clone() };
        &fixed
    };
    let mut atlas = match settings {
        AtlasSettings::Grid(g) => grid::layout(scene, g),
        AtlasSettings::Charts(c) => charts::layout(scene, c),
        AtlasSettings::FromFile(f) => from_file::layout(scene, f),
    }?;
    atlas.moving = moving;
    let (cards, card_materials) = cards::shadow_cards(&atlas.scene);
    atlas.shadow_cards = cards.len();
    atlas.scene.meshes.extend(cards);
    atlas.scene.materials.extend(card_materials);
    Ok(atlas)
}

/// Errors of atlas layout, each saying what to change.
#[derive(Debug, thiserror::Error)]
pub enum AtlasError {
    #[error("mesh \"{mesh}\": {what} of vertex {vertex} is not finite")]
    NonFinite { mesh: String, what: &'static str, vertex: usize },
    #[error("batch '{material}': {triangles} triangles need a {k}×{k} grid; at most {max} texels per side gives cells of {cell} texels (< {min}); raise --atlas-size or use --atlas charts")]
    GridTooFine { material: String, triangles: usize, k: u32, max: u32, cell: u32, min: u32 },
    #[error("atlas size {0} is not a power of two")]
    NotPowerOfTwo(u32),
    #[error("texel size {0} is not a positive number")]
    BadTexelSize(f32),
    #[error("texel size {texel_size} m needs about {texels} texels of surface, more than {max}; raise --texel-size")]
    TooManyTexels { texels: u64, max: u64, texel_size: f32 },
    #[error("the layout needs {pages} pages, more than the {max} allowed; raise --max-pages, --max-page-size or --texel-size")]
    TooManyPages { pages: usize, max: u32 },
    #[error("a triangle needs {need} texels but pages are at most {max}; raise --texel-size")]
    ChartTooLarge { need: u32, max: u32 },
    /// The file's TEXCOORD_1 failed the check (`--uv2 from-file`); the report names the file,
    /// the meshes and their problems.
    #[error("{0}")]
    InvalidUv2(Box<Uv2Report>),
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
