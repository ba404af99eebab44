//! The scene's sky from `scenes[i].extras.lumel_sky`: `{"color": [r, g, b]}` (constant
//! radiance, cd/m²) or `{"uri": "sky.exr", "intensity": k}` (an equirectangular `.exr`/`.hdr`
//! beside the file).

use super::buffers::percent_decode;
use super::values::{read, read_array, NON_NEGATIVE};
use crate::fs::sandbox::Sandbox;
use glam::Vec3;
use lumel_scene::Sky;
use serde_json::Value;
use std::path::Path;

/// The sky of scene `index`, if it names one; the error is a message without the file name.
pub(super) fn scene_sky(
    json: &Value,
    index: usize,
    sandbox: &Sandbox,
    dir: &Path,
) -> Result<Option<Sky>, String> {
    let v = &json["scenes"][index]["extras"]["lumel_sky"];
    if v.is_null() {
        return Ok(None);
    }
    let what = format!("/scenes/{index}/extras/lumel_sky");
    let intensity = read(&v["intensity"], &format!("{what}/intensity"), &NON_NEGATIVE)?.unwrap_or(1.0);
    if let Some(c) = v.get("color") {
        let rgb = read_array::<3>(c, &format!("{what}/color"), &NON_NEGATIVE, "three numbers ≥ 0 (cd/m²)")?;
        let rgb = rgb.ok_or_else(|| format!("{what}/color: null is not three numbers ≥ 0 (cd/m²)"))?;
        return Ok(Some(Sky::Uniform(Vec3::from(rgb) * intensity)));
    }
    let Some(uri) = v["uri"].as_str() else {
        return Err(format!("{what} has neither \"color\" nor \"uri\""));
    };
    let name = percent_decode(uri);
    let bytes = sandbox.read(dir, uri, &name).map_err(|e| format!("{what}: {e}"))?;
    crate::sky::decode_environment(&bytes, Path::new(&name), intensity, sandbox)
        .map(|m| Some(Sky::Map(m)))
        .map_err(|e| format!("{what} \"{uri}\": {e}"))
}
