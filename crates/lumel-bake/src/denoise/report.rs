//! What one denoise did.

/// Figures of one denoise.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct DenoiseReport {
    /// Texels filtered (with a guide, on a page with a texel size).
    pub texels: u64,
    /// Passes run.
    pub passes: u32,
    /// Mean number of neighbours with weight, per texel and pass (the texel itself excluded).
    pub mean_neighbours: f64,
    /// Share of the neighbours' weight that came from another page.
    pub cross_page_share: f64,
    /// Wall time, seconds.
    pub seconds: f64,
}
