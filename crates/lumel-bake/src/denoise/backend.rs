//! Which filter denoises a bake's pages ([`Denoiser`]).

use super::error::DenoiserError;

/// The filter that denoises the baked pages when
/// [`BakeSettings::denoise`](crate::BakeSettings::denoise) is set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Denoiser {
    /// lumel's world-space joint bilateral filter ([`crate::denoise()`]), with the parameters
    /// in `BakeSettings::denoise`.
    #[default]
    Builtin,
    /// Intel Open Image Denoise's `RTLightmap` filter, page by page in atlas space, after the
    /// empty texels between charts are padded from the charts (`denoise::pad`). Needs the
    /// `oidn` cargo feature and `libOpenImageDenoise` at run time; `BakeSettings::denoise`'s
    /// parameters are not read.
    Oidn,
}

impl Denoiser {
    /// Every backend, in the order the command line lists them.
    pub const ALL: [Denoiser; 2] = [Denoiser::Builtin, Denoiser::Oidn];

    /// The backend's name on the command line and in manifests.
    pub fn name(self) -> &'static str {
        match self {
            Denoiser::Builtin => "builtin",
            Denoiser::Oidn => "oidn",
        }
    }

    /// Whether this build of lumel can run the backend (OIDN: the `oidn` feature; whether the
    /// library loads is for [`Denoiser::check`] to say).
    pub fn built(self) -> bool {
        match self {
            Denoiser::Builtin => true,
            Denoiser::Oidn => cfg!(feature = "oidn"),
        }
    }

    /// Whether the backend can run here: the builtin always; OIDN when the feature is on and
    /// a CPU device and its lightmap filter can be made.
    pub fn check(self) -> Result<(), DenoiserError> {
        match self {
            Denoiser::Builtin => Ok(()),
            #[cfg(feature = "oidn")]
            Denoiser::Oidn => super::oidn::probe(),
            #[cfg(not(feature = "oidn"))]
            Denoiser::Oidn => Err(DenoiserError::NotBuilt),
        }
    }
}

impl std::fmt::Display for Denoiser {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Denoiser {
    type Err = DenoiserError;

    fn from_str(s: &str) -> Result<Self, DenoiserError> {
        Denoiser::ALL.into_iter().find(|d| d.name() == s).ok_or_else(|| DenoiserError::Unknown(s.to_string()))
    }
}

/// Per page and texel (row-major): whether a triangle owns the texel.
pub fn owned_texels(atlas: &lumel_atlas::Atlas) -> Vec<Vec<bool>> {
    use rayon::prelude::*;
    let pages = atlas.pages.iter();
    pages
        .map(|p| {
            (0..p.texel_count() as u32)
                .into_par_iter()
                .map(|i| p.owner(i % p.width, i / p.width).is_some())
                .collect()
        })
        .collect()
}

/// [`Denoiser::Oidn`] over a bake's irradiance `pages` and its grey AO pages, on the current
/// rayon pool's thread count: the seconds it took.
pub(crate) fn oidn_pages(
    atlas: &lumel_atlas::Atlas,
    pages: &mut [lumel_scene::Lightmap],
    ao: Option<&mut [lumel_scene::Lightmap]>,
) -> Result<f64, DenoiserError> {
    #[cfg(feature = "oidn")]
    {
        let t = std::time::Instant::now();
        let owned = owned_texels(atlas);
        let threads = rayon::current_num_threads();
        super::denoise_oidn(pages, &owned, threads)?;
        if let Some(ao) = ao {
            super::denoise_oidn(ao, &owned, threads)?;
        }
        Ok(t.elapsed().as_secs_f64())
    }
    #[cfg(not(feature = "oidn"))]
    {
        let _ = (atlas, pages, ao);
        Err(DenoiserError::NotBuilt)
    }
}
