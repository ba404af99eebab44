//! The scene's sky from `scenes[i].extras.lumel_sky`: `{"color": [r, g, b]}` (constant
//! radiance, cd/m²) or `{"uri": "sky.exr", "intensity": k}` (an equirectangular `.exr`/`.hdr`
//! beside the file).

use super::buffers::percent_decode;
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
    let what = format!("scene {index} extras.lumel_sky");
    let intensity = match &v["intensity"] {
        Value::Null => 1.0,
        i => match i.as_f64() {
            Some(k) if k.is_finite() && k >= 0.0 => k as f32,
            _ => return Err(format!("{what}.intensity {i} is not a finite non-negative number")),
        },
    };
    if let Some(c) = v.get("color") {
        let rgb: Option<Vec<f32>> = c
            .as_array()
            .filter(|a| a.len() == 3)
            .and_then(|a| a.iter().map(|x| x.as_f64().map(|x| x as f32)).collect::<Option<Vec<f32>>>());
        return match rgb {
            Some(rgb) if rgb.iter().all(|x| x.is_finite() && *x >= 0.0) => {
                Ok(Some(Sky::Uniform(Vec3::from_slice(&rgb) * intensity)))
            }
            _ => Err(format!("{what}.color {c} is not three finite non-negative numbers")),
        };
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
