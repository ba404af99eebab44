//! `[[probe_volume]]` and `[[light_probe]]`: where the bake puts irradiance probes.

use super::raw::{RawLightProbe, RawProbeVolume};
use super::reader::Reader;
use crate::Result;
use glam::Vec3;
use lumel_scene::{ProbePoint, ProbeVolume};
use toml::Spanned;

impl Reader<'_> {
    pub(super) fn probe_volume(&self, i: usize, v: &Spanned<RawProbeVolume>) -> Result<ProbeVolume> {
        let raw = v.get_ref();
        let what = format!("probe_volume {i}");
        let (min, max) = (Vec3::from(*raw.min.get_ref()), Vec3::from(*raw.max.get_ref()));
        if !min.is_finite() {
            return Err(self.at(&raw.min, &format!("{what}: min is not finite")));
        }
        if !max.is_finite() {
            return Err(self.at(&raw.max, &format!("{what}: max is not finite")));
        }
        if !min.cmplt(max).all() {
            return Err(
                self.at(&raw.max, &format!("{what}: min {min} must be below max {max} on every axis"))
            );
        }
        let spacing = match &raw.spacing {
            Some(s) if !(s.get_ref().is_finite() && *s.get_ref() > 0.0) => {
                return Err(self
                    .at(s, &format!("{what}: spacing {} is not a positive number of metres", s.get_ref())))
            }
            s => s.as_ref().map(|s| *s.get_ref()),
        };
        let name = raw.name.clone().unwrap_or_else(|| format!("manifest probe volume {i}"));
        Ok(ProbeVolume { name, min, max, spacing })
    }

    pub(super) fn light_probe(&self, i: usize, p: &Spanned<RawLightProbe>) -> Result<ProbePoint> {
        let raw = p.get_ref();
        let position = Vec3::from(*raw.position.get_ref());
        if !position.is_finite() {
            return Err(self.at(&raw.position, &format!("light_probe {i}: position is not finite")));
        }
        let name = raw.name.clone().unwrap_or_else(|| format!("manifest light probe {i}"));
        Ok(ProbePoint { name, position })
    }
}
