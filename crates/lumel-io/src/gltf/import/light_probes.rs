//! The root extension `LUMEL_light_probes` (docs/LUMEL_light_probes.md) read back into
//! [`LightProbes`]: every count, index and number checked, each error naming the JSON place.

use super::buffers::Accessors;
use crate::gltf::light_probes::{EXTENSION, MAX_GRID_PROBES, MAX_RESOLUTION};
use crate::{Error, Result};
use glam::{UVec3, Vec3};
use gltf::accessor::{DataType, Dimensions};
use lumel_scene::light_probes::{LightProbe, LightProbes, ProbeGrid};
use serde_json::Value;

/// The baked probes of the document, `None` without the extension.
pub(super) fn read(json: &Value, doc: &gltf::Document, acc: &Accessors) -> Result<Option<LightProbes>> {
    let e = &json["extensions"][EXTENSION];
    if e.is_null() {
        return Ok(None);
    }
    let path = acc.path;
    let place = format!("extensions.{EXTENSION}");
    let bad = |at: &str, m: String| Error::invalid(path, format!("{place}{at}: {m}"));
    if !e.is_object() {
        return Err(bad("", format!("{e} is not an object")));
    }
    let resolution =
        e["resolution"].as_u64().filter(|r| (1..=MAX_RESOLUTION as u64).contains(r)).ok_or_else(|| {
            bad(".resolution", format!("{} is not an integer in 1..={MAX_RESOLUTION}", e["resolution"]))
        })? as u32;
    let list = e["grids"].as_array().ok_or_else(|| bad(".grids", format!("{} is not a list", e["grids"])))?;
    let mut grids = Vec::new();
    let mut next = 0u64;
    for (k, g) in list.iter().enumerate() {
        let grid = read_grid(g, next).map_err(|m| Error::invalid(path, format!("{place}.grids[{k}]{m}")))?;
        next += grid.len() as u64;
        grids.push(grid);
    }
    let first_point = e["firstPoint"].as_u64().filter(|&f| f == next).ok_or_else(|| {
        bad(".firstPoint", format!("{} is not {next}, the probes the grids hold", e["firstPoint"]))
    })? as usize;

    let accessor = |key: &str| -> Result<gltf::Accessor> {
        let i = e[key]
            .as_u64()
            .ok_or_else(|| bad(&format!(".{key}"), format!("{} is not an accessor index", e[key])))?;
        doc.accessors().nth(i as usize).ok_or_else(|| {
            bad(
                &format!(".{key}"),
                format!("accessor {i} does not exist ({} accessors)", doc.accessors().len()),
            )
        })
    };
    // Each accessor's type and count, before anything of it is read.
    let check = |key: &str, a: &gltf::Accessor, dims: Dimensions, ty: DataType, count: usize| -> Result<()> {
        let at = format!(".{key}");
        if a.dimensions() != dims || a.data_type() != ty || a.normalized() {
            let norm = if a.normalized() { " normalized" } else { "" };
            return Err(bad(
                &at,
                format!(
                    "accessor {} has type {:?} {:?}{norm}, expected {dims:?} {ty:?}",
                    a.index(),
                    a.dimensions(),
                    a.data_type()
                ),
            ));
        }
        if a.count() != count {
            let m = format!("accessor {} has {} elements, expected {count}", a.index(), a.count());
            return Err(bad(&at, m));
        }
        Ok(())
    };
    let positions = accessor("positions")?;
    let n = positions.count();
    if n < first_point || n == 0 {
        return Err(bad(
            ".positions",
            format!("accessor {} has {n} probes but the grids hold {first_point}", positions.index()),
        ));
    }
    let texels = (resolution * resolution) as usize;
    let (irradiance, validity, visibility) =
        (accessor("irradiance")?, accessor("validity")?, accessor("visibility")?);
    check("positions", &positions, Dimensions::Vec3, DataType::F32, n)?;
    check("irradiance", &irradiance, Dimensions::Vec3, DataType::F32, 9 * n)?;
    check("validity", &validity, Dimensions::Scalar, DataType::U8, n)?;
    let visibility_count = n
        .checked_mul(texels)
        .ok_or_else(|| bad(".visibility", format!("{n} probes × {texels} texels overflow")))?;
    check("visibility", &visibility, Dimensions::Vec2, DataType::F32, visibility_count)?;

    let label = |key: &str| format!("{place}.{key}");
    let finite = |key: &str, v: Vec<f32>, dims: usize| -> Result<Vec<f32>> {
        match v.iter().position(|c| !c.is_finite()) {
            Some(i) => Err(bad(&format!(".{key}"), format!("element {} is not finite", i / dims))),
            None => Ok(v),
        }
    };
    let p = finite("positions", acc.floats(&positions, &label("positions"), Dimensions::Vec3)?, 3)?;
    let sh = finite("irradiance", acc.floats(&irradiance, &label("irradiance"), Dimensions::Vec3)?, 3)?;
    let valid = acc.indices(&validity, &label("validity"))?;
    if let Some(i) = valid.iter().position(|&v| v > 1) {
        return Err(bad(".validity", format!("element {i} is {}, not 1 (valid) or 0 (invalid)", valid[i])));
    }
    let vis = finite("visibility", acc.floats(&visibility, &label("visibility"), Dimensions::Vec2)?, 2)?;
    let probes = (0..n)
        .map(|i| LightProbe {
            position: Vec3::from_slice(&p[3 * i..3 * i + 3]),
            sh: std::array::from_fn(|k| Vec3::from_slice(&sh[27 * i + 3 * k..27 * i + 3 * k + 3])),
            valid: valid[i] == 1,
        })
        .collect();
    let visibility = vis.chunks_exact(2).map(|d| [d[0], d[1]]).collect();
    Ok(Some(LightProbes { grids, probes, first_point, resolution, visibility }))
}

/// One entry of `grids`, which must start at probe `first`; an error starts with the key at
/// fault (`.counts …`) or `: ` for the entry as a whole.
fn read_grid(g: &Value, first: u64) -> std::result::Result<ProbeGrid, String> {
    if !g.is_object() {
        return Err(format!(": {g} is not an object"));
    }
    let name = match &g["name"] {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        v => return Err(format!(".name {v} is not a string")),
    };
    let vec3 = |key: &str| -> std::result::Result<Vec3, String> {
        let a = g[key].as_array().filter(|a| a.len() == 3);
        let v: Option<Vec<f32>> = a
            .and_then(|a| a.iter().map(|x| x.as_f64().map(|x| x as f32).filter(|x| x.is_finite())).collect());
        v.map(|v| Vec3::from_slice(&v))
            .ok_or_else(|| format!(".{key} {} is not three finite numbers", g[key]))
    };
    let (min, max) = (vec3("min")?, vec3("max")?);
    if !min.cmplt(max).all() {
        return Err(format!(": min {min} is not below max {max} on every axis"));
    }
    let counts = g["counts"].as_array().filter(|a| a.len() == 3).and_then(|a| {
        let c: Option<Vec<u32>> = a
            .iter()
            .map(|x| x.as_u64().filter(|&c| c >= 1 && c <= u32::MAX as u64).map(|c| c as u32))
            .collect();
        c.map(|c| UVec3::from_slice(&c))
    });
    let counts = counts.ok_or_else(|| format!(".counts {} is not three integers ≥ 1", g["counts"]))?;
    let total = counts.x as u64 * counts.y as u64 * counts.z as u64;
    if total > MAX_GRID_PROBES {
        return Err(format!(".counts {counts} make {total} probes, more than {MAX_GRID_PROBES}"));
    }
    if g["first"].as_u64() != Some(first) {
        return Err(format!(".first {} is not {first}, where the grids before it end", g["first"]));
    }
    Ok(ProbeGrid { name, min, max, counts, first: first as usize })
}
