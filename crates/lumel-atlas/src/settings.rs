//! What a layout is asked for: the G.L grid, charts, or the file's own lightmap UV.

use crate::{ChartSettings, GridSettings, TexelDensity};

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

/// Settings of a layout that keeps the file's own lightmap UV ([`AtlasSettings::FromFile`]).
#[derive(Clone, Debug)]
pub struct FromFileSettings {
    /// World units per texel; `None` keeps the size of a lightmap the file binds to the
    /// material, else takes it from `density` and the scene's area.
    pub texel_size: Option<f32>,
    /// The automatic texel size.
    pub density: TexelDensity,
    /// Largest page side in texels.
    pub max_page_size: u32,
    /// What to do when the file's UVs fail the check.
    pub on_invalid: OnInvalid,
}

impl Default for FromFileSettings {
    fn default() -> Self {
        Self {
            texel_size: None,
            density: TexelDensity::default(),
            max_page_size: 2048,
            on_invalid: OnInvalid::Error,
        }
    }
}

/// What happens when TEXCOORD_1 has errors (warnings never stop the layout).
#[derive(Clone, Debug)]
pub enum OnInvalid {
    /// Refuse with [`AtlasError::InvalidUv2`], naming the file, the meshes and their problems.
    Error,
    /// Lay the scene out with this generated layout; [`Atlas::uv2`] says why.
    Fallback(Box<AtlasSettings>),
}
