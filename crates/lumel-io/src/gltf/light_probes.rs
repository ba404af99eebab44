//! Irradiance light probes in glTF ([`lumel_scene::light_probes`]).
//!
//! **Where they go**, read from node `extras`: a node with `lumel_probe_volume` (`true` or an
//! object, every key optional: `spacing` in metres) is a [`ProbeVolume`] whose box is the world
//! AABB of the node's local cube [−1, 1]³ (a Blender cube empty of size 1); a node with
//! `lumel_light_probe` (`true` or `{}`) is a [`ProbePoint`] at its world origin. `false` is
//! neither.
//!
//! **What they hold once baked** travels in the root extension [`EXTENSION`]
//! (docs/LUMEL_light_probes.md): written by [`crate::gltf::export`], read back by
//! [`crate::gltf::import`]; each grid also as a Bevy irradiance volume KTX2 beside the .glb
//! ([`crate::codec::irradiance_volume`]).

use super::extras::ExtrasError;
use glam::{Mat4, Vec3};
use lumel_scene::light_probes::{LightProbes, ProbePoint, ProbeVolume};
use serde_json::Value;

/// The glTF root extension holding the baked probes.
pub const EXTENSION: &str = "LUMEL_light_probes";

/// Largest side of a probe's octahedral visibility map the extension accepts, in texels.
pub const MAX_RESOLUTION: u32 = 64;

/// Most probes one grid may hold (its counts' product).
pub const MAX_GRID_PROBES: u64 = 1 << 24;

/// The node extra that makes a node a probe volume.
pub const VOLUME_KEY: &str = "lumel_probe_volume";

/// The node extra that makes a node a hand-placed probe.
pub const POINT_KEY: &str = "lumel_light_probe";

/// The probe volume of node `index` (named `name`, placed at `world`), if its extras declare one.
pub fn volume_from_node(
    json: &Value,
    index: usize,
    name: &str,
    world: Mat4,
) -> Result<Option<ProbeVolume>, ExtrasError> {
    let v = &json["nodes"][index]["extras"][VOLUME_KEY];
    let what = format!("node {index} extras.{VOLUME_KEY}");
    let spacing = match v {
        Value::Null | Value::Bool(false) => return Ok(None),
        Value::Bool(true) => None,
        Value::Object(o) => match o.get("spacing") {
            None | Some(Value::Null) => None,
            Some(s) => Some(
                s.as_f64()
                    .map(|s| s as f32)
                    .filter(|s| s.is_finite() && *s > 0.0)
                    .ok_or_else(|| format!("{what}.spacing {s} is not a positive number of metres"))?,
            ),
        },
        other => return Err(format!("{what} {other} is not an object (or true)").into()),
    };
    let (min, max) = world_box(world);
    if !(min.is_finite() && max.is_finite()) {
        return Err(format!("{what}: the node's box is not finite").into());
    }
    if !min.cmplt(max).all() {
        let size = max - min;
        return Err(format!(
            "{what}: the node's box [-1, 1]³ has zero size in world space ({} × {} × {} m; a scale of 0?)",
            size.x, size.y, size.z
        )
        .into());
    }
    Ok(Some(ProbeVolume { name: name.to_string(), min, max, spacing }))
}

/// The hand-placed probe of node `index`, if its extras declare one.
pub fn point_from_node(
    json: &Value,
    index: usize,
    name: &str,
    world: Mat4,
) -> Result<Option<ProbePoint>, ExtrasError> {
    match &json["nodes"][index]["extras"][POINT_KEY] {
        Value::Null | Value::Bool(false) => Ok(None),
        Value::Bool(true) | Value::Object(_) => {
            Ok(Some(ProbePoint { name: name.to_string(), position: world.w_axis.truncate() }))
        }
        other => Err(format!("node {index} extras.{POINT_KEY} {other} is not true or an object").into()),
    }
}

/// Whether node `index`'s extras ask for its meshes to be lit by the probes instead of a
/// lightmap page (`lumel_probe_lit: true`).
pub fn probe_lit(json: &Value, index: usize) -> Result<bool, ExtrasError> {
    match &json["nodes"][index]["extras"][PROBE_LIT_KEY] {
        Value::Null => Ok(false),
        Value::Bool(b) => Ok(*b),
        other => Err(format!("node {index} extras.{PROBE_LIT_KEY} {other} is not true or false").into()),
    }
}

/// The node extras key of a probe-lit node's meshes.
pub const PROBE_LIT_KEY: &str = "lumel_probe_lit";

/// The world AABB of the cube [−1, 1]³ under `world`.
pub fn world_box(world: Mat4) -> (Vec3, Vec3) {
    (0..8).fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), k| {
        let c = Vec3::new(
            if k & 1 == 0 { -1.0 } else { 1.0 },
            if k & 2 == 0 { -1.0 } else { 1.0 },
            if k & 4 == 0 { -1.0 } else { 1.0 },
        );
        let p = world.transform_point3(c);
        (lo.min(p), hi.max(p))
    })
}

/// Checks `lp` is a set the extension can hold and a runtime can read: grids tiling the first
/// probes in order (each at least one probe per axis, at most [`MAX_GRID_PROBES`], min < max),
/// the hand-placed ones after,
/// `resolution` in 1..=[`MAX_RESOLUTION`], `resolution²` visibility texels a probe, every number
/// finite.
pub fn check(lp: &LightProbes) -> Result<(), String> {
    if !(1..=MAX_RESOLUTION).contains(&lp.resolution) {
        return Err(format!("resolution {} is not 1 to {MAX_RESOLUTION} texels", lp.resolution));
    }
    let mut next = 0usize;
    for (k, g) in lp.grids.iter().enumerate() {
        let what = format!("grid {k} \"{}\"", g.name);
        let total = g.counts.x as u64 * g.counts.y as u64 * g.counts.z as u64;
        if g.counts.min_element() == 0 || total > MAX_GRID_PROBES {
            return Err(format!(
                "{what} has counts {} (at least 1 per axis, at most {MAX_GRID_PROBES} probes)",
                g.counts
            ));
        }
        if !(g.min.is_finite() && g.max.is_finite() && g.min.cmplt(g.max).all()) {
            return Err(format!("{what}: box {} .. {} is not finite with min < max", g.min, g.max));
        }
        if g.first != next {
            return Err(format!("{what} starts at probe {} but the grids before it end at {next}", g.first));
        }
        next = next.saturating_add(total as usize);
    }
    if lp.first_point != next || next > lp.probes.len() {
        return Err(format!(
            "the grids hold {next} probes but first_point is {} of {} probes",
            lp.first_point,
            lp.probes.len()
        ));
    }
    let texels = (lp.resolution * lp.resolution) as usize;
    if lp.visibility.len() != lp.probes.len() * texels {
        return Err(format!(
            "visibility holds {} texels, not {} probes × {texels}",
            lp.visibility.len(),
            lp.probes.len()
        ));
    }
    for (i, p) in lp.probes.iter().enumerate() {
        if !p.position.is_finite() || !p.sh.iter().all(|c| c.is_finite()) {
            return Err(format!("probe {i} has a non-finite position or coefficient"));
        }
    }
    if let Some(t) = lp.visibility.iter().position(|v| !v.iter().all(|d| d.is_finite())) {
        return Err(format!("visibility texel {} of probe {} is not finite", t % texels, t / texels));
    }
    Ok(())
}
