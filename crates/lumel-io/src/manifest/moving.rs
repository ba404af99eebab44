//! `[[probes]]` and `[[motions]]`: what a manifest adds for reflections and moving meshes.

use super::numbers::FINITE;
use super::raw::{RawMotion, RawProbe};
use super::reader::Reader;
use crate::Result;
use glam::Vec3;
use lumel_scene::{Motion, Probe};
use toml::Spanned;

impl Reader<'_> {
    pub(super) fn probe(&self, i: usize, p: &Spanned<RawProbe>) -> Result<Probe> {
        let raw = p.get_ref();
        let bad = |m: String| self.at(p, &format!("probe {i}: {m}"));
        let size = raw.size.unwrap_or(128);
        if !(4..=2048).contains(&size) {
            return Err(bad(format!("size {size} is not 4 to 2048 texels")));
        }
        let faces = raw.faces_per_frame.unwrap_or(6);
        if !(1..=6).contains(&faces) {
            return Err(bad(format!("faces_per_frame {faces} is not 1 to 6")));
        }
        if raw.on_change && !raw.dynamic {
            return Err(bad("on_change needs dynamic = true".into()));
        }
        let (at, key) = (p.span(), format!("probes[{i}]"));
        self.numbers(at.clone(), &format!("{key}.position"), raw.position, FINITE)?;
        let lo = self.within(&at, &format!("{key}.box_min"), raw.box_min, FINITE)?;
        let hi = self.within(&at, &format!("{key}.box_max"), raw.box_max, FINITE)?;
        let box_extent = match (lo, hi) {
            (None, None) => None,
            (Some(lo), Some(hi)) if (0..3).all(|k| lo[k] < hi[k]) => Some((Vec3::from(lo), Vec3::from(hi))),
            (Some(_), Some(_)) => return Err(bad("box_min must be below box_max on every axis".into())),
            _ => return Err(bad("box_min and box_max go together".into())),
        };
        Ok(Probe {
            name: raw.name.clone().unwrap_or_else(|| format!("manifest probe {i}")),
            position: Vec3::from(raw.position),
            size,
            box_extent,
            dynamic: raw.dynamic,
            faces_per_frame: faces,
            on_change: raw.on_change,
            exclude: raw.exclude.clone(),
        })
    }

    pub(super) fn motion(&self, i: usize, m: &Spanned<RawMotion>) -> Result<Motion> {
        let raw = m.get_ref();
        let (at, key) = (m.span(), format!("motions[{i}]"));
        let bad = |msg: &str| self.at(m, &format!("{key}: {msg}"));
        let axis = Vec3::from(self.numbers(at.clone(), &format!("{key}.axis"), raw.axis, FINITE)?);
        if axis.length() < 1e-6 {
            return Err(bad("axis is not a non-zero direction"));
        }
        self.numbers(at.clone(), &format!("{key}.pivot"), raw.pivot, FINITE)?;
        self.number(at, &format!("{key}.period"), raw.period, FINITE)?;
        if raw.period == 0.0 {
            return Err(bad("period 0 is not a non-zero number of seconds (negative: the other way)"));
        }
        Ok(Motion {
            mesh: raw.mesh.clone(),
            pivot: Vec3::from(raw.pivot),
            axis: axis.normalize(),
            period: raw.period,
        })
    }
}
