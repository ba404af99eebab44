//! Values a scene may hold that are legal but probably a mistake: a light that gives no
//! light, a surface that reflects (nearly) all of it, a scene with nothing to light it.
//! Loaders refuse what a format forbids; these are only warnings, for the user to read.
//!
//! ```
//! use lumel_scene::{lint, Light, Scene};
//!
//! let mut scene = Scene::default();
//! scene.lights.push(Light { name: "lamp".into(), intensity: 0.0, ..Light::default() });
//! let odd = lint::oddities(&scene);
//! assert_eq!(odd[0].to_string(), "light 'lamp' has zero intensity or a black colour: it gives no light");
//! ```

use crate::{Scene, Sky};
use std::fmt;

/// A base colour above this (any channel, with no texture) reflects nearly all light: a closed
/// room of it keeps bouncing light, and looks washed out next to real materials (white paint
/// is about 0.8).
pub const BRIGHT_ALBEDO: f32 = 0.95;

/// One odd value of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Oddity {
    /// A light whose intensity or colour is zero.
    DarkLight {
        /// The light's name.
        light: String,
    },
    /// A material with no base colour texture whose base colour exceeds [`BRIGHT_ALBEDO`].
    BrightAlbedo {
        /// The material's name.
        material: String,
        /// Its largest base colour channel.
        albedo: f32,
    },
    /// No light, no emissive surface and no sky: everything bakes black.
    NoLight,
}

impl fmt::Display for Oddity {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Oddity::DarkLight { light } => {
                write!(f, "light '{light}' has zero intensity or a black colour: it gives no light")
            }
            Oddity::BrightAlbedo { material, albedo } => write!(
                f,
                "material '{material}' reflects {:.0} % of the light (base colour {albedo}); real surfaces \
                 reflect at most about {:.0} % (white paint 80 %)",
                albedo * 100.0,
                BRIGHT_ALBEDO * 100.0
            ),
            Oddity::NoLight => {
                write!(f, "the scene has no light, no emissive surface and no sky: it bakes black")
            }
        }
    }
}

/// The odd values of `scene`, lights first, then materials (each used by a mesh), then the
/// scene as a whole.
pub fn oddities(scene: &Scene) -> Vec<Oddity> {
    let mut odd = Vec::new();
    for l in &scene.lights {
        if l.intensity == 0.0 || l.color.max_element() == 0.0 {
            odd.push(Oddity::DarkLight { light: l.name.clone() });
        }
    }
    for (k, m) in scene.materials.iter().enumerate() {
        let used = scene.meshes.iter().any(|mesh| mesh.material == k);
        let albedo = m.base_color.truncate().max_element();
        if used && m.base_color_texture.is_none() && albedo > BRIGHT_ALBEDO {
            odd.push(Oddity::BrightAlbedo { material: m.name.clone(), albedo });
        }
    }
    let lit = scene.lights.iter().any(|l| l.intensity > 0.0 && l.color.max_element() > 0.0);
    let glows = scene.meshes.iter().any(|mesh| {
        let m = scene.materials.get(mesh.material);
        m.is_some_and(|m| m.emissive.max_element() > 0.0)
    });
    let sky = match &scene.sky {
        Some(Sky::Uniform(l)) => l.max_element() > 0.0,
        Some(Sky::Map(_)) => true,
        None => false,
    };
    if !(scene.meshes.is_empty() || lit || glows || sky) {
        odd.push(Oddity::NoLight);
    }
    odd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Light, Material, Mesh};
    use glam::{Vec3, Vec4};

    fn room(albedo: f32, light: f32) -> Scene {
        let mut s = Scene::default();
        let grey = Material {
            name: "wall".into(),
            base_color: Vec4::new(albedo, 0.5, 0.5, 1.0),
            ..Default::default()
        };
        s.materials.push(grey);
        s.materials.push(Material { name: "unused".into(), base_color: Vec4::ONE, ..Default::default() });
        s.meshes.push(Mesh { material: 0, ..Default::default() });
        s.lights.push(Light { name: "lamp".into(), intensity: light, color: Vec3::ONE, ..Light::default() });
        s
    }

    #[test]
    fn odd_values_are_named_and_ordinary_ones_pass() {
        assert!(oddities(&room(0.8, 100.0)).is_empty());
        let odd = oddities(&room(1.0, 0.0));
        assert_eq!(
            odd,
            [
                Oddity::DarkLight { light: "lamp".into() },
                Oddity::BrightAlbedo { material: "wall".into(), albedo: 1.0 },
                Oddity::NoLight,
            ]
        );
        let mut sky = room(0.8, 0.0);
        sky.sky = Some(Sky::Uniform(Vec3::splat(0.5)));
        assert_eq!(oddities(&sky), [Oddity::DarkLight { light: "lamp".into() }]);
    }
}
