//! The atlas's one error type.

use crate::from_file::Uv2Report;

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
        /// The smallest cell side allowed ([`crate::GridSettings::min_cell_texels`]).
        min: u32,
    },
    /// [`crate::GridSettings::atlas_size`] is not a power of two.
    #[error("atlas size {0} is not a power of two")]
    NotPowerOfTwo(u32),
    /// A texel size (the settings' or a mesh's) is zero, negative or not finite.
    #[error("texel size {0} is not a positive number")]
    BadTexelSize(f32),
    /// The texel size would give more than [`crate::charts::MAX_TEXELS`] texels of surface.
    #[error("texel size {texel_size} m needs about {texels} texels of surface, more than {max}; raise the texel size (ChartSettings::texel_size, FromFileSettings::texel_size)")]
    TooManyTexels {
        /// Texels of surface the layout would need.
        texels: u64,
        /// The most allowed.
        max: u64,
        /// The texel size, metres.
        texel_size: f32,
    },
    /// The charts need more pages than [`crate::ChartSettings::max_pages`].
    #[error("the layout needs {pages} pages, more than the {max} allowed; raise the page limit, the page size or the texel size (ChartSettings::max_pages, max_page_size, texel_size)")]
    TooManyPages {
        /// Pages the layout needs.
        pages: usize,
        /// Pages allowed.
        max: u32,
    },
    /// One triangle (or chart) is larger, at its texel size, than the largest page: only a
    /// texel size the scene or the settings give can do that.
    #[error("{place} needs {need} texels but pages are at most {max}; give it a larger texel size (a node's, mesh's or material's extras.lumel_texel_size, or ChartSettings::texel_size) or larger pages (ChartSettings::max_page_size)")]
    ChartTooLarge {
        /// Texels per side it needs.
        need: u32,
        /// The largest page side ([`crate::ChartSettings::max_page_size`]).
        max: u32,
        /// Which triangle of which mesh, or which chart.
        place: String,
    },
    /// The file's TEXCOORD_1 failed the check ([`crate::AtlasSettings::FromFile`] with
    /// [`crate::OnInvalid::Error`]); the report names the file, the meshes and their problems.
    #[error("{0}")]
    InvalidUv2(Box<Uv2Report>),
}
