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
pub mod from_file;
pub mod grid;
pub mod layout;

pub use charts::ChartSettings;
pub use density::TexelDensity;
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
    /// A scene built in code has a NaN or infinite position or normal.
    #[error("mesh \"{mesh}\": {what} of vertex {vertex} is not finite")]
    NonFinite {
        /// The mesh's name.
        mesh: String,
        /// `position` or `normal`.
        what: &'static str,
        /// The first such vertex.
        vertex: usize,
    },
    /// A grid batch has too many triangles for its page: its cells would be too small.
    #[error("batch '{material}': {triangles} triangles need a {k}×{k} grid; at most {max} texels per side gives cells of {cell} texels (< {min}); raise the page size (GridSettings::atlas_size, max_atlas_size) or use a chart atlas (AtlasSettings::Charts)")]
    GridTooFine {
        /// The batch's material name.
        material: String,
        /// Triangles of the batch.
        triangles: usize,
        /// Cells per side they need.
        k: u32,
        /// The page side, texels.
        max: u32,
        /// The cell side that gives, texels.
        cell: u32,
        /// The smallest cell side allowed ([`GridSettings::min_cell_texels`]).
        min: u32,
    },
    /// [`GridSettings::atlas_size`] is not a power of two.
    #[error("atlas size {0} is not a power of two")]
    NotPowerOfTwo(u32),
    /// A texel size (the settings' or a mesh's) is zero, negative or not finite.
    #[error("texel size {0} is not a positive number")]
    BadTexelSize(f32),
    /// The texel size would give more than [`charts::MAX_TEXELS`] texels of surface.
    #[error("texel size {texel_size} m needs about {texels} texels of surface, more than {max}; raise the texel size (ChartSettings::texel_size, FromFileSettings::texel_size)")]
    TooManyTexels {
        /// Texels of surface the layout would need.
        texels: u64,
        /// The most allowed.
        max: u64,
        /// The texel size, metres.
        texel_size: f32,
    },
    /// The charts need more pages than [`ChartSettings::max_pages`].
    #[error("the layout needs {pages} pages, more than the {max} allowed; raise the page limit, the page size or the texel size (ChartSettings::max_pages, max_page_size, texel_size)")]
    TooManyPages {
        /// Pages the layout needs.
        pages: usize,
        /// Pages allowed.
        max: u32,
    },
    /// One triangle is larger, at the texel size, than the largest page.
    #[error("a triangle needs {need} texels but pages are at most {max}; raise the texel size (ChartSettings::texel_size)")]
    ChartTooLarge {
        /// Texels per side the triangle needs.
        need: u32,
        /// The largest page side ([`ChartSettings::max_page_size`]).
        max: u32,
    },
    /// The file's TEXCOORD_1 failed the check ([`AtlasSettings::FromFile`] with
    /// [`OnInvalid::Error`]); the report names the file, the meshes and their problems.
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
