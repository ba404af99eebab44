//! Sky light from files and command lines: equirectangular HDR environment maps (Radiance
//! `.hdr` or OpenEXR) and constant colours.

use crate::sandbox::{Sandbox, DEFAULT_MAX_MEMORY};
use crate::{hdr, EnvironmentMap, Result, SceneError, Sky};
use std::path::Path;

/// Largest environment map accepted (16k × 8k).
const MAX_TEXELS: u64 = 1 << 27;

impl EnvironmentMap {
    /// Reads an equirectangular radiance map (`.hdr` or `.exr`, linear RGB, cd/m² before
    /// `intensity`), laid out as [`EnvironmentMap::direction`] says: the top row looks up (+Y),
    /// the left column towards −X, the centre towards +X.
    pub fn read(path: &Path, intensity: f32) -> Result<EnvironmentMap> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("exr" | "hdr")) {
            return Err(SceneError::invalid(
                path,
                "unsupported environment map format (expected .hdr or .exr)",
            ));
        }
        let bytes = std::fs::read(path).map_err(|e| SceneError::io(path, e))?;
        let budget = Sandbox::budget_only(DEFAULT_MAX_MEMORY);
        Self::decode(&bytes, path, intensity, &budget).map_err(|m| SceneError::invalid(path, m))
    }

    /// Decodes a map from its bytes (the format from `name`'s extension), holding no more than
    /// `max_memory` bytes for it; the error is a message without the file name.
    pub fn from_memory(
        bytes: &[u8],
        name: &Path,
        intensity: f32,
        max_memory: u64,
    ) -> std::result::Result<EnvironmentMap, String> {
        Self::decode(bytes, name, intensity, &Sandbox::budget_only(max_memory))
    }

    /// Decodes a map's bytes (the format from `name`'s extension), its texels charged to the
    /// sandbox's budget before they are allocated; the error is a message without the file name.
    pub(crate) fn decode(
        bytes: &[u8],
        name: &Path,
        intensity: f32,
        sandbox: &Sandbox,
    ) -> std::result::Result<EnvironmentMap, String> {
        let ext = name.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let (width, height, texels) = match ext.as_deref() {
            Some("exr") => {
                let cost = hdr::exr_cost(bytes)?;
                let what = format!("an EXR environment map of {} texels", cost.texels);
                sandbox.charge(cost.bytes(12), &what)?;
                let lm = hdr::decode_exr(bytes)?;
                (lm.width, lm.height, lm.texels)
            }
            Some("hdr") => {
                let img = sandbox.decode_image(bytes).map_err(|e| format!("Radiance HDR: {e}"))?.to_rgb32f();
                let (w, h) = img.dimensions();
                (w, h, img.pixels().map(|p| p.0).collect())
            }
            _ => return Err("unsupported environment map format (expected .hdr or .exr)".into()),
        };
        let map = EnvironmentMap { width, height, texels, intensity };
        map.check()?;
        Ok(map)
    }

    /// Fails unless the map is non-empty, not too large, and every radiance is finite and
    /// non-negative.
    pub fn check(&self) -> std::result::Result<(), String> {
        let n = self.width as u64 * self.height as u64;
        if n == 0 || n > MAX_TEXELS || self.texels.len() as u64 != n {
            return Err(format!(
                "environment map is {}x{} with {} texels (at most {MAX_TEXELS} texels)",
                self.width,
                self.height,
                self.texels.len()
            ));
        }
        if !self.intensity.is_finite() || self.intensity < 0.0 {
            return Err(format!(
                "environment intensity {} is not a finite non-negative number",
                self.intensity
            ));
        }
        if let Some(i) = self.texels.iter().position(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0)) {
            let (x, y) = (i as u32 % self.width, i as u32 / self.width);
            return Err(format!(
                "environment texel ({x}, {y}) is {:?}: not finite and non-negative",
                self.texels[i]
            ));
        }
        Ok(())
    }
}

/// A sky from a command-line value: `none`, a constant radiance `r,g,b` (cd/m²), or the path
/// of an equirectangular `.hdr`/`.exr` map. `intensity` scales either.
pub fn parse_sky(spec: &str, intensity: f32) -> Result<Option<Sky>> {
    let bad = |m: String| SceneError::invalid(Path::new(spec), m);
    if !intensity.is_finite() || intensity < 0.0 {
        return Err(bad(format!("sky intensity {intensity} is not a finite non-negative number")));
    }
    if spec.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    if parts.len() == 3 {
        if let Ok(c) = parts.iter().map(|p| p.parse::<f32>()).collect::<std::result::Result<Vec<_>, _>>() {
            if c.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(bad("sky colour must be three finite non-negative numbers".into()));
            }
            return Ok(Some(Sky::Uniform(glam::Vec3::from_slice(&c) * intensity)));
        }
    }
    EnvironmentMap::read(Path::new(spec), intensity).map(|m| Some(Sky::Map(m)))
}
