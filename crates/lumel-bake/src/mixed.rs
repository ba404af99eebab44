//! Mixed lighting, as Unity's and Godot's shadowmask mode: the runtime draws the direct light
//! of chosen lights (with specular highlights, and on objects that move), the lightmaps hold
//! everything else, those lights' bounced light included, and a shadowmask holds their baked
//! visibility so static shadows stay soft and cheap.

use lumel_scene::{LightKind, Scene};

/// The most runtime lights a shadowmask holds: one RGBA channel each.
pub const MAX_RUNTIME_LIGHTS: usize = 4;

/// Why the scene's lights cannot be drawn at run time.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{lights} runtime lights, but a shadowmask holds {max}: mark at most {max} (extras.lumel_runtime)")]
pub struct TooManyRuntimeLights {
    /// The lights chosen: the marked punctual lights, or all of them.
    pub lights: usize,
    /// [`MAX_RUNTIME_LIGHTS`].
    pub max: usize,
}

/// Marks the runtime lights of `scene`, a shadowmask channel each in scene order
/// ([`lumel_scene::Light::runtime`]): the punctual lights (point, spot, directional) already
/// marked (`runtime` set, by a file's `lumel_runtime` or an earlier mixed bake), or, when none
/// is, every punctual light. A bake of the scene then keeps only their bounced light in the
/// pages and their visibility in the shadowmask. Area lights, emissive surfaces and the sky
/// stay baked. Returns the lights marked.
///
/// ```
/// let mut scene = lumel_builtin::load("cornell").unwrap();
/// scene.lights.push(lumel_scene::Light::default()); // a point light
/// assert_eq!(lumel_bake::mixed::runtime_lights(&mut scene), Ok(1));
/// assert_eq!(scene.lights.last().unwrap().runtime, Some(0));
/// ```
pub fn runtime_lights(scene: &mut Scene) -> Result<usize, TooManyRuntimeLights> {
    let punctual =
        |k: &LightKind| matches!(k, LightKind::Point | LightKind::Spot { .. } | LightKind::Directional);
    let any_marked = scene.lights.iter().any(|l| punctual(&l.kind) && l.runtime.is_some());
    let chosen = |l: &lumel_scene::Light| punctual(&l.kind) && (!any_marked || l.runtime.is_some());
    let count = scene.lights.iter().filter(|l| chosen(l)).count();
    if count > MAX_RUNTIME_LIGHTS {
        return Err(TooManyRuntimeLights { lights: count, max: MAX_RUNTIME_LIGHTS });
    }
    let mut channel = 0;
    for l in &mut scene.lights {
        let runtime = chosen(l).then_some(channel);
        l.runtime = runtime;
        channel += runtime.is_some() as u8;
    }
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumel_scene::Light;

    #[test]
    fn punctual_lights_get_a_channel_each_and_area_lights_stay_baked() {
        let area = Light { kind: LightKind::Disk { radius: 0.5 }, ..Default::default() };
        let sun = Light { kind: LightKind::Directional, ..Default::default() };
        let mut scene = Scene { lights: vec![Light::default(), area, sun], ..Default::default() };
        assert_eq!(runtime_lights(&mut scene), Ok(2));
        let channels: Vec<Option<u8>> = scene.lights.iter().map(|l| l.runtime).collect();
        assert_eq!(channels, [Some(0), None, Some(1)]);
        // Marked lights alone, when some are.
        scene.lights[0].runtime = None;
        assert_eq!(runtime_lights(&mut scene), Ok(1));
        assert_eq!(scene.lights.iter().map(|l| l.runtime).collect::<Vec<_>>(), [None, None, Some(0)]);
        scene.lights = vec![Light::default(); 5];
        assert_eq!(runtime_lights(&mut scene), Err(TooManyRuntimeLights { lights: 5, max: 4 }));
    }
}
