//! `[[billboards]]`: an emitter that scatters billboards of one sprite sheet in a box, with
//! jittered size, rotation and start time (deterministic: a seeded hash per instance).

use super::layers::Loaded;
use super::numbers::{Legal, FINITE, NON_NEGATIVE, POSITIVE, UNIT};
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
        let (at, key) = (b.span(), format!("billboards[{i}]"));
        let bad = |msg: String| self.at(b, &format!("{key}: {msg}"));
        let k = |name: &str| format!("{key}.{name}");
        let fps = self.scalar(&at, &k("fps"), raw.fps, NON_NEGATIVE)?;
        let cutoff = self.scalar(&at, &k("cutoff"), raw.cutoff, UNIT)?;
        let tint = self.within(&at, &k("tint"), raw.tint, NON_NEGATIVE)?;
        let intensity = self.scalar(&at, &k("intensity"), raw.intensity, NON_NEGATIVE)?;
        let soft_distance = self.scalar(&at, &k("soft_distance"), raw.soft_distance, NON_NEGATIVE)?;
        let axis = self.within(&at, &k("axis"), raw.axis, FINITE)?;
        let position = self.numbers(at.clone(), &k("position"), raw.position, FINITE)?;
        let spread = self.within(&at, &k("spread"), raw.spread, NON_NEGATIVE)?;
        let size = self.within(&at, &k("size"), raw.size, POSITIVE)?;
        let size_jitter = Legal::between(0.0, 0.999_999, "in [0, 1)");
        let size_j = self.scalar(&at, &k("size_jitter"), raw.size_jitter, size_jitter)?.unwrap_or(0.0);
        let rot_j = self.scalar(&at, &k("rotation_jitter"), raw.rotation_jitter, FINITE)?.unwrap_or(0.0);
        let start_j = self.scalar(&at, &k("start_jitter"), raw.start_jitter, NON_NEGATIVE)?.unwrap_or(0.0);
        let sheet = self.texture(&raw.sheet, true, loaded)?;
        let play = match &raw.play {
            None => PlayMode::Loop,
            Some(p) => PlayMode::from_name(p)
                .ok_or_else(|| bad(format!("play \"{p}\" is not loop, once or ping-pong")))?,
        };
        let blend = match raw.blend.as_deref().unwrap_or("alpha") {
            "alpha-test" => BillboardBlend::AlphaTest(cutoff.unwrap_or(0.5)),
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
                let a = Vec3::from(axis.unwrap_or([0.0, 1.0, 0.0]));
                if a.length() <= 1e-6 {
                    return Err(bad("axis is not a non-zero direction".into()));
                }
                Orientation::Cylindrical(a.normalize())
            }
            other => return Err(bad(format!("orientation \"{other}\" is not spherical or cylindrical"))),
        };
        let (cols, rows) = (raw.cols.unwrap_or(1), raw.rows.unwrap_or(1));
        let size = Vec2::from(size.unwrap_or([1.0, 1.0]));
        let (centre, spread) = (Vec3::from(position), Vec3::from(spread.unwrap_or([0.0; 3])));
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
            fps: fps.unwrap_or(0.0),
            play,
            blend_frames: raw.blend_frames.unwrap_or(false),
            orientation,
            blend,
            tint: tint.map_or(Vec4::ONE, Vec4::from),
            lit: raw.lit.unwrap_or(true),
            intensity: intensity.unwrap_or(1.0),
            soft_distance: soft_distance.unwrap_or(0.0),
            cast_shadows: raw.cast_shadows.unwrap_or(false),
            instances,
        };
        set.validate(loaded.textures.len()).map_err(|e| bad(e.0))?;
        Ok(set)
    }
}
