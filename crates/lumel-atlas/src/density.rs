//! The automatic texel size: a density in real units that follows the scene's scale.

/// How the automatic texel size follows the scene: `per_metre` texels per metre of surface,
/// raised for a small scene until it has `min_texels`, lowered for a large one so it has at
/// most `max_texels`. A room and a building get `per_metre`; a tabletop object gets enough
/// texels to show its shadows; a city stays within the budget.
///
/// ```
/// use lumel_atlas::TexelDensity;
///
/// let density = TexelDensity::default();
/// // A 5 m × 4 m × 3 m room (94 m² of surface) gets the density as asked.
/// assert_eq!(density.texel_size(94.0), 1.0 / density.per_metre);
/// // A 20 cm object gets at least `min_texels`.
/// let small = density.texel_size(0.24);
/// assert!((0.24 / (small * small) - density.min_texels as f32).abs() < 1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexelDensity {
    /// Texels per metre (the side of a texel is 1 / `per_metre` metres).
    pub per_metre: f32,
    /// Fewest texels a scene is given: a smaller scene gets smaller texels.
    pub min_texels: u32,
    /// Most texels a scene is given: a larger scene gets larger texels.
    pub max_texels: u32,
}

impl Default for TexelDensity {
    fn default() -> Self {
        Self { per_metre: 50.0, min_texels: 1 << 16, max_texels: 1 << 20 }
    }
}

impl TexelDensity {
    /// The side of a texel, metres, for a scene of `area` m² of surface.
    pub fn texel_size(&self, area: f32) -> f32 {
        let size = 1.0 / self.per_metre;
        let finest = (area / self.min_texels.max(1) as f32).sqrt();
        let coarsest = (area / self.max_texels.max(1) as f32).sqrt();
        size.min(finest).max(coarsest).max(1e-6)
    }
}
