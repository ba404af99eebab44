//! `[[probes]]` and `[[motions]]`: what a manifest adds for reflections and moving meshes.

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
        let finite = |v: &[f32; 3]| v.iter().all(|c| c.is_finite());
        if !finite(&raw.position) {
            return Err(bad("position is not finite".into()));
        }
        let box_extent = match (raw.box_min, raw.box_max) {
            (None, None) => None,
            (Some(lo), Some(hi)) if finite(&lo) && finite(&hi) && (0..3).all(|k| lo[k] < hi[k]) => {
                Some((Vec3::from(lo), Vec3::from(hi)))
            }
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
        let bad = |msg: &str| self.at(m, &format!("motion {i}: {msg}"));
        let axis = Vec3::from(raw.axis);
        if !axis.is_finite() || axis.length() < 1e-6 {
            return Err(bad("axis is not a non-zero direction"));
        }
        if !raw.pivot.iter().all(|c| c.is_finite()) {
            return Err(bad("pivot is not finite"));
        }
        if !raw.period.is_finite() || raw.period == 0.0 {
            return Err(bad("period is not a non-zero number of seconds"));
        }
        Ok(Motion {
            mesh: raw.mesh.clone(),
            pivot: Vec3::from(raw.pivot),
            axis: axis.normalize(),
            period: raw.period,
        })
    }
}
