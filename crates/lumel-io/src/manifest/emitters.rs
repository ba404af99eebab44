//! `[[billboards]]`: an emitter that scatters billboards of one sprite sheet in a box, with
//! jittered size, rotation and start time (deterministic: a seeded hash per instance).

use super::layers::Loaded;
use super::raw::RawBillboards;
use super::reader::Reader;
use crate::Result;
use glam::{Vec2, Vec3, Vec4};
use lumel_builtin::procedural::rand;
use lumel_scene::{BillboardBlend, BillboardInstance, BillboardSet, Orientation, PlayMode};
use toml::Spanned;

impl Reader<'_> {
    pub(super) fn billboards(
        &self,
        i: usize,
        b: &Spanned<RawBillboards>,
        loaded: &mut Loaded,
    ) -> Result<BillboardSet> {
        let raw = b.get_ref();
        let bad = |msg: String| self.at(b, &format!("billboards {i}: {msg}"));
        let sheet = self.texture(&raw.sheet, true, loaded)?;
        let play = match &raw.play {
            None => PlayMode::Loop,
            Some(p) => PlayMode::from_name(p)
                .ok_or_else(|| bad(format!("play \"{p}\" is not loop, once or ping-pong")))?,
        };
        let blend = match raw.blend.as_deref().unwrap_or("alpha") {
            "alpha-test" => BillboardBlend::AlphaTest(raw.cutoff.unwrap_or(0.5)),
            "alpha" => BillboardBlend::Alpha,
            "additive" => BillboardBlend::Additive,
            "premultiplied" => BillboardBlend::Premultiplied,
            other => {
                return Err(bad(format!(
                    "blend \"{other}\" is not alpha-test, alpha, additive or premultiplied"
                )))
            }
        };
        let orientation = match raw.orientation.as_deref().unwrap_or("spherical") {
            "spherical" => Orientation::Spherical,
            "cylindrical" => {
                let a = Vec3::from(raw.axis.unwrap_or([0.0, 1.0, 0.0]));
                if !(a.is_finite() && a.length() > 1e-6) {
                    return Err(bad("axis is not a non-zero direction".into()));
                }
                Orientation::Cylindrical(a.normalize())
            }
            other => return Err(bad(format!("orientation \"{other}\" is not spherical or cylindrical"))),
        };
        let (cols, rows) = (raw.cols.unwrap_or(1), raw.rows.unwrap_or(1));
        let size = Vec2::from(raw.size.unwrap_or([1.0, 1.0]));
        let (centre, spread) = (Vec3::from(raw.position), Vec3::from(raw.spread.unwrap_or([0.0; 3])));
        let jitter = |x: Option<f32>| x.unwrap_or(0.0);
        let (size_j, rot_j, start_j) =
            (jitter(raw.size_jitter), jitter(raw.rotation_jitter), jitter(raw.start_jitter));
        if !(centre.is_finite()
            && spread.is_finite()
            && size_j.is_finite()
            && rot_j.is_finite()
            && start_j.is_finite())
        {
            return Err(bad("position, spread and the jitters must be finite".into()));
        }
        if !(0.0..1.0).contains(&size_j) {
            return Err(bad(format!("size_jitter {size_j} is not in 0..1")));
        }
        let count = raw.count.unwrap_or(1);
        if count > 1_000_000 {
            return Err(bad(format!("count {count} is more than 1 000 000")));
        }
        // The instances are a declared size like any other: charged before they are made.
        let bytes = count as u64 * std::mem::size_of::<BillboardInstance>() as u64;
        self.sandbox.charge(bytes, &format!("{count} billboard instances")).map_err(|e| bad(e.into()))?;
        let seed = raw.seed.unwrap_or(1);
        let r = |k: u32, c: i32| rand(k as i32, c, seed) * 2.0 - 1.0;
        let instances = (0..count)
            .map(|k| BillboardInstance {
                position: centre + spread * Vec3::new(r(k, 0), r(k, 1), r(k, 2)),
                size: size * (1.0 + size_j * r(k, 3)),
                rotation: rot_j * r(k, 4),
                start: start_j * (r(k, 5) * 0.5 + 0.5),
                light: None,
            })
            .collect();
        let set = BillboardSet {
            name: raw.name.clone().unwrap_or_else(|| format!("manifest billboards {i}")),
            sheet,
            cols,
            rows,
            frames: raw.frames.unwrap_or(cols * rows),
            fps: raw.fps.unwrap_or(0.0),
            play,
            blend_frames: raw.blend_frames.unwrap_or(false),
            orientation,
            blend,
            tint: raw.tint.map_or(Vec4::ONE, Vec4::from),
            lit: raw.lit.unwrap_or(true),
            intensity: raw.intensity.unwrap_or(1.0),
            soft_distance: raw.soft_distance.unwrap_or(0.0),
            cast_shadows: raw.cast_shadows.unwrap_or(false),
            instances,
        };
        set.validate(loaded.textures.len()).map_err(|e| bad(e.0))?;
        Ok(set)
    }
}
