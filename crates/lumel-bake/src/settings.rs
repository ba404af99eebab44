//! What a bake computes ([`BakeSettings`]) and what it may use to compute it ([`Resources`]).

use crate::denoise::{DenoiseSettings, Denoiser};
pub use crate::integrator::{AoSettings, Samples};

/// What the bake computes: sampling, bounces, the channels baked and the filters after. Two
/// bakes of one atlas with equal settings give the same bytes, whatever their [`Resources`].
#[derive(Clone, Debug)]
pub struct BakeSettings {
    /// Tile side in texels.
    pub tile_size: u32,
    /// Ray offset as a fraction of the scene's bounding-box diagonal.
    pub relative_eps: f32,
    /// Relaxation sweeps of seam stitching after the bake (chart atlases, `seams/`);
    /// 0 leaves chart borders as baked.
    pub seam_sweeps: u32,
    /// Points per texel at which direct light is sampled (one sample of every light each).
    pub direct_samples: Samples,
    /// Most diffuse bounces after direct light (0: direct only). Bounces stop earlier once
    /// one adds less than [`BOUNCE_TOLERANCE`](crate::BOUNCE_TOLERANCE) of the light.
    pub bounces: u32,
    /// Final-gather rays per texel.
    pub indirect_samples: Samples,
    /// Bake the AO channel.
    pub ao: Option<AoSettings>,
    /// Probe rays per texel deciding whether its point lies inside geometry (0: no test).
    pub leak_probes: u32,
    /// Emissive surfaces light the scene (sampled as area lights).
    pub emissive_lights: bool,
    /// Filter the Monte Carlo noise of the final pages (world-space, guided by position,
    /// normal, albedo and each texel's variance); `None` keeps them as estimated.
    pub denoise: Option<DenoiseSettings>,
    /// Which filter denoises when `denoise` is set: the builtin one above (default) or Open
    /// Image Denoise ([`Denoiser::Oidn`], the `oidn` feature), which ignores its parameters.
    pub denoiser: Denoiser,
    /// Bake a directional lightmap too ([`Lightmap::direction`]): per texel the dominant
    /// direction of the incident light and its directionality, for normal-mapped surfaces.
    pub directional: bool,
    /// Bake irradiance probes after the pages ([`crate::probes`]): for moving meshes and
    /// materials without a page. `None`: no probes.
    pub probes: Option<crate::ProbeSettings>,
}

impl Default for BakeSettings {
    fn default() -> Self {
        Self {
            tile_size: 64,
            relative_eps: 1e-4,
            seam_sweeps: 8,
            direct_samples: Samples { min: 4, max: 16, target: 0.05 },
            bounces: 64,
            indirect_samples: Samples { min: 16, max: 64, target: 0.15 },
            ao: None,
            leak_probes: 4,
            emissive_lights: true,
            denoise: Some(DenoiseSettings::default()),
            denoiser: Denoiser::Builtin,
            directional: false,
            probes: Some(crate::ProbeSettings::default()),
        }
    }
}

impl BakeSettings {
    /// Passes over the texels: direct light, then the final gather when there are bounces.
    pub fn passes(&self) -> u32 {
        1 + self.bounces.min(1)
    }

    /// Whether this build and machine can bake with these settings' denoiser: the
    /// [`Denoiser::check`] of [`BakeSettings::denoiser`] when denoising is on.
    pub fn check_denoiser(&self) -> Result<(), crate::denoise::DenoiserError> {
        match self.denoise {
            Some(_) => self.denoiser.check(),
            None => Ok(()),
        }
    }

    /// The paper's bake: one point per texel, direct light from the scene's lights only.
    pub fn direct_only() -> Self {
        Self {
            direct_samples: Samples { min: 1, max: 1, target: 0.0 },
            bounces: 0,
            leak_probes: 0,
            emissive_lights: false,
            denoise: None,
            probes: None,
            ..Default::default()
        }
    }
}

/// What a bake may use: threads and memory. They change how long a bake takes and whether it
/// fits, never its bytes.
#[derive(Clone, Debug, Default)]
pub struct Resources {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Bytes the bake may hold ([`crate::memory`]): pages are baked in groups that fit, and a
    /// budget too small for one page fails before the bake starts; `None`: no bound.
    pub max_memory: Option<u64>,
    /// Bytes the caller holds beside the atlas (the scene it was laid out from), charged to
    /// `max_memory`. [`Baker::bake`](crate::Baker::bake) counts the scene it is given itself.
    pub held_bytes: u64,
}
