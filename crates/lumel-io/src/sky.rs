//! Sky light from files and command lines: equirectangular HDR environment maps (Radiance
//! `.hdr` or OpenEXR) and constant colours.

use crate::fs::sandbox::{DecodeError, Sandbox, DEFAULT_MAX_MEMORY};
use crate::{codec::hdr, Error, Result};
use lumel_scene::{EnvironmentMap, Sky};
use std::path::Path;

/// Reads an equirectangular radiance map (`.hdr` or `.exr`, linear RGB, cd/m² before
/// `intensity`), laid out as [`EnvironmentMap::direction`](lumel_scene::EnvironmentMap::direction) says: the top row looks up (+Y),
/// the left column towards −X, the centre towards +X.
pub fn read_environment(path: &Path, intensity: f32) -> Result<EnvironmentMap> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("exr" | "hdr")) {
        return Err(Error::invalid(path, "unsupported environment map format (expected .hdr or .exr)"));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let budget = Sandbox::budget_only(DEFAULT_MAX_MEMORY);
    decode_environment(&bytes, path, intensity, &budget).map_err(|m| Error::invalid(path, m))
}

/// Decodes a map from its bytes (the format from `name`'s extension), holding no more than
/// `max_memory` bytes for it; the error names no file.
pub fn environment_from_memory(
    bytes: &[u8],
    name: &Path,
    intensity: f32,
    max_memory: u64,
) -> std::result::Result<EnvironmentMap, DecodeError> {
    decode_environment(bytes, name, intensity, &Sandbox::budget_only(max_memory)).map_err(DecodeError)
}

/// Decodes a map's bytes (the format from `name`'s extension), its texels charged to the
/// sandbox's budget before they are allocated; the error is a message without the file name.
pub(crate) fn decode_environment(
    bytes: &[u8],
    name: &Path,
    intensity: f32,
    sandbox: &Sandbox,
) -> std::result::Result<EnvironmentMap, String> {
    let ext = name.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let (width, height, texels) = match ext.as_deref() {
        Some("exr") => {
            let cost = hdr::exr_cost(bytes).map_err(|e| e.0)?;
            let what = format!("an EXR environment map of {} texels", cost.texels);
            sandbox.charge(cost.bytes(12), &what)?;
            let lm = hdr::decode_exr(bytes).map_err(|e| e.0)?;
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
    map.check().map_err(|e| e.0)?;
    Ok(map)
}

/// A sky from a command-line value: `none`, a constant radiance `r,g,b` (cd/m²), or the path
/// of an equirectangular `.hdr`/`.exr` map. `intensity` scales either.
pub fn parse_sky(spec: &str, intensity: f32) -> Result<Option<Sky>> {
    let bad = |m: String| Error::invalid(Path::new(spec), m);
    if !intensity.is_finite() || intensity < 0.0 {
        return Err(bad(format!("sky intensity {intensity} is not a finite number ≥ 0")));
    }
    if spec.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    if parts.len() == 3 {
        if let Ok(c) = parts.iter().map(|p| p.parse::<f32>()).collect::<std::result::Result<Vec<_>, _>>() {
            if let Some(k) = c.iter().position(|v| !v.is_finite() || *v < 0.0) {
                let m = format!("sky colour component {k}, {}, is not a finite number ≥ 0 (cd/m²)", parts[k]);
                return Err(bad(m));
            }
            return Ok(Some(Sky::Uniform(glam::Vec3::from_slice(&c) * intensity)));
        }
    }
    read_environment(Path::new(spec), intensity).map(|m| Some(Sky::Map(m)))
}
