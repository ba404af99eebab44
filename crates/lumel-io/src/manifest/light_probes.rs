//! `[[probe_volume]]` and `[[light_probe]]`: where the bake puts irradiance probes.

use super::numbers::{FINITE, POSITIVE};
use super::raw::{RawLightProbe, RawProbeVolume};
use super::reader::Reader;
use crate::Result;
use glam::Vec3;
use lumel_scene::{ProbePoint, ProbeVolume};
use toml::Spanned;

impl Reader<'_> {
    pub(super) fn probe_volume(&self, i: usize, v: &Spanned<RawProbeVolume>) -> Result<ProbeVolume> {
        let raw = v.get_ref();
        let what = format!("probe_volume[{i}]");
        let min =
            Vec3::from(self.numbers(raw.min.span(), &format!("{what}.min"), *raw.min.get_ref(), FINITE)?);
        let max =
            Vec3::from(self.numbers(raw.max.span(), &format!("{what}.max"), *raw.max.get_ref(), FINITE)?);
        if !min.cmplt(max).all() {
            return Err(
                self.at(&raw.max, &format!("{what}: min {min} must be below max {max} on every axis"))
            );
        }
        let spacing = self.spanned(&raw.spacing, &format!("{what}.spacing"), POSITIVE)?;
        let name = raw.name.clone().unwrap_or_else(|| format!("manifest probe volume {i}"));
        Ok(ProbeVolume { name, min, max, spacing })
    }

    pub(super) fn light_probe(&self, i: usize, p: &Spanned<RawLightProbe>) -> Result<ProbePoint> {
        let raw = p.get_ref();
        let key = format!("light_probe[{i}].position");
        let position =
            Vec3::from(self.numbers(raw.position.span(), &key, *raw.position.get_ref(), FINITE)?);
        let name = raw.name.clone().unwrap_or_else(|| format!("manifest light probe {i}"));
        Ok(ProbePoint { name, position })
    }
}
