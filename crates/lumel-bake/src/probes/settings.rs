//! What a probe bake places and how it bakes each probe.

/// Where probes go and how each is baked.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSettings {
    /// Distance between probes (metres) of a volume that gives none, and of the default volume
    /// over the scene when the scene places no probes. `None`: [`DEFAULT_SPACING`], and the
    /// default volume at least [`MIN_CELLS`](super::placement::MIN_CELLS) cells along its longest side.
    pub spacing: Option<f32>,
    /// Most probes over all volumes: a volume too fine for it is spaced wider, evenly.
    pub max_probes: usize,
    /// Rays per probe (a spherical Fibonacci set).
    pub rays: u32,
    /// Side of each probe's octahedral visibility map, texels.
    pub resolution: u32,
    /// Samples of each area light, sphere light or sun disc from each probe.
    pub light_samples: u32,
}

impl Default for ProbeSettings {
    fn default() -> Self {
        Self { spacing: None, max_probes: 2048, rays: 1024, resolution: 16, light_samples: 16 }
    }
}

/// Probe spacing when the settings give none, metres: rooms get a probe a metre.
pub const DEFAULT_SPACING: f32 = 1.0;
