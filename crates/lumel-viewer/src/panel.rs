//! The overlay's side panel: pass toggles onto [`RenderOptions`], atlas views, cameras, scene
//! time and the frame's statistics.

use lumel_render::{FrameStats, RenderOptions, SurfaceView};
use lumel_scene::{LightmapFilter, Scene};

/// What the panel shows and edits besides the render options.
pub struct Controls {
    /// Scene time stands still (`Space`).
    pub paused: bool,
    /// The orbit camera drives the view, not the fly camera (`O`).
    pub orbit: bool,
    /// The scene camera last picked (the viewer jumps to it when it changes).
    pub camera: usize,
    /// The scene cameras' names, in order.
    pub camera_names: Vec<String>,
    /// Set by the screenshot button; the viewer takes it and clears it.
    pub screenshot: bool,
    /// Frames per second, as last measured.
    pub fps: f64,
    /// The first page's own filter, shown when nothing is forced.
    pub page_filter: LightmapFilter,
    /// The lights the dynamic-lights switch turns on: those given, else the scene's punctual
    /// ones (shaded per fragment on top of the lightmap, which already holds them).
    pub scene_lights: Vec<lumel_scene::Light>,
    /// The scene has runtime lights (mixed lighting): the panel switches them.
    pub mixed: bool,
    /// Baked irradiance probes: (probes, invalid ones); `None` without.
    pub light_probes: Option<(usize, usize)>,
    /// The density view's reference: the scene's mean, texels per metre.
    pub density_ref: u32,
    /// The exposure the viewer started with; the slider moves in stops about it.
    pub base_exposure: f32,
    /// The materials with layers: (material index, name, one label per layer).
    pub layered: Vec<(usize, String, Vec<String>)>,
    /// The lightmap pages with their charts outlined.
    pub atlas: crate::atlas_view::AtlasWindow,
    /// The scene's lighting presets, when it has them.
    pub presets: Option<crate::presets::PresetSwitch>,
}

/// The lights the dynamic-lights switch can shade per fragment: the punctual ones but the
/// runtime lights of mixed lighting (the renderer draws those already).
pub fn punctual_lights(scene: &Scene) -> Vec<lumel_scene::Light> {
    let punctual =
        |l: &&lumel_scene::Light| lumel_render::view::DynamicLight::new(l).is_some() && l.runtime.is_none();
    scene.lights.iter().filter(punctual).cloned().collect()
}

/// A layer as the panel lists it: its stage, operation and mask (`lit: modulate × ao`).
pub fn layer_label(l: &lumel_scene::MaterialLayer) -> String {
    let invert = if l.mask.invert { "1 − " } else { "" };
    format!("{}: {} × {invert}{}", l.stage.name(), l.op.name(), l.mask.source.name())
}

impl Controls {
    /// The controls of `scene` viewed with `opts`: nothing paused, the first camera.
    pub fn new(scene: &Scene, opts: &RenderOptions) -> Self {
        Self {
            paused: false,
            orbit: false,
            camera: 0,
            camera_names: scene.cameras.iter().map(|c| c.name.clone()).collect(),
            screenshot: false,
            fps: 0.0,
            page_filter: scene.lightmaps.first().map_or(LightmapFilter::Nearest, |l| l.filter),
            scene_lights: if opts.dynamic_lights.is_empty() {
                punctual_lights(scene)
            } else {
                opts.dynamic_lights.clone()
            },
            mixed: scene.lights.iter().any(|l| l.runtime.is_some()),
            light_probes: scene
                .light_probes
                .as_ref()
                .map(|p| (p.probes.len(), p.probes.iter().filter(|p| !p.valid).count())),
            density_ref: mean_texel_density(scene).map_or(1, |d| d.round().max(1.0) as u32),
            base_exposure: if opts.exposure.is_finite() && opts.exposure > 0.0 { opts.exposure } else { 1.0 },
            layered: scene
                .materials
                .iter()
                .enumerate()
                .filter(|(_, m)| !m.layers.is_empty())
                .map(|(i, m)| (i, m.name.clone(), m.layers.iter().map(layer_label).collect()))
                .collect(),
            atlas: Default::default(),
            presets: None,
        }
    }
}

/// The area-weighted RMS lightmap density of `scene`, texels per metre: √(texel area / surface
/// area) over the triangles that have a lightmap. `None` without any.
pub fn mean_texel_density(scene: &Scene) -> Option<f32> {
    let (mut texels, mut area) = (0.0f64, 0.0f64);
    for mesh in &scene.meshes {
        let Some(uv1) = &mesh.uv1 else { continue };
        let page = scene.materials.get(mesh.material).and_then(|m| m.lightmap).map(|r| r.page);
        let Some(lm) = page.and_then(|p| scene.lightmaps.get(p)) else { continue };
        let (w, h) = (lm.width as f64, lm.height as f64);
        for t in mesh.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
            let (Some(&pa), Some(&pb), Some(&pc)) =
                (mesh.positions.get(a), mesh.positions.get(b), mesh.positions.get(c))
            else {
                continue;
            };
            let (Some(&ua), Some(&ub), Some(&uc)) = (uv1.get(a), uv1.get(b), uv1.get(c)) else { continue };
            area += 0.5 * (pb - pa).cross(pc - pa).length() as f64;
            texels += 0.5 * ((ub - ua).perp_dot(uc - ua) as f64).abs() * w * h;
        }
    }
    (area > 0.0 && texels > 0.0).then(|| (texels / area).sqrt() as f32)
}

/// Draws the panel; edits `opts` and `c` in place.
pub fn panel(
    ui: &mut egui::Ui,
    opts: &mut RenderOptions,
    c: &mut Controls,
    stats: &FrameStats,
    scene: &Scene,
) {
    egui::Panel::left("lumel").resizable(false).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| contents(ui, opts, c, stats));
    });
    c.atlas.show(ui.ctx(), scene, opts.exposure);
}

fn contents(ui: &mut egui::Ui, opts: &mut RenderOptions, c: &mut Controls, stats: &FrameStats) {
    {
        ui.heading("lumel");
        ui.label(format!("{:.0} fps", c.fps));
        ui.label(format!("CPU {:.2} ms", stats.cpu_ms));
        ui.label(match stats.gpu_ms {
            Some(g) => format!("GPU {g:.2} ms"),
            None => "GPU: no timestamps".into(),
        });
        ui.label(format!("{} draw calls", stats.draw_calls));
        ui.label(format!("{} texture binds", stats.texture_binds));
        ui.label(format!("{} triangles", stats.triangles));
        ui.separator();

        if let Some(p) = c.presets.as_mut() {
            p.ui(ui);
        }
        ui.checkbox(&mut opts.lightmap, "Lightmap (L)");
        let mut nearest = opts.force_filter.unwrap_or(c.page_filter) == LightmapFilter::Nearest;
        if ui.checkbox(&mut nearest, "Nearest texels (F)").changed() {
            opts.force_filter =
                Some(if nearest { LightmapFilter::Nearest } else { LightmapFilter::Bilinear });
        }
        ui.add(egui::Slider::new(&mut opts.ao_strength, 0.0..=1.0).text("AO strength"));
        // In stops about the start, so the slider's range never clamps the exposure.
        let mut stops = (opts.exposure / c.base_exposure).log2();
        if ui.add(egui::Slider::new(&mut stops, -8.0..=8.0).text("Exposure (stops)")).changed() {
            opts.exposure = c.base_exposure * stops.exp2();
        }
        ui.checkbox(&mut opts.reflections, "Reflections");
        ui.checkbox(&mut opts.billboards, "Billboards");
        ui.checkbox(&mut opts.normal_maps, "Normal maps");
        if c.mixed {
            ui.checkbox(&mut opts.runtime_lights, "Runtime lights (mixed)");
        }
        if let Some((probes, invalid)) = c.light_probes {
            ui.checkbox(&mut opts.light_probes, "Light probes (what moves)");
            ui.checkbox(
                &mut opts.show_light_probes,
                format!("Show {probes} probes ({invalid} invalid, red)"),
            );
        }
        if !c.scene_lights.is_empty() {
            let mut on = !opts.dynamic_lights.is_empty();
            if ui.checkbox(&mut on, "Dynamic lights").changed() {
                opts.dynamic_lights = if on { c.scene_lights.clone() } else { Vec::new() };
            }
        }
        layer_switches(ui, opts, c);
        ui.separator();

        ui.label("Surfaces (V)");
        let density = SurfaceView::TexelDensity { density_ref: c.density_ref };
        ui.radio_value(&mut opts.surface_view, SurfaceView::Shaded, "Shaded");
        ui.radio_value(&mut opts.surface_view, SurfaceView::Batches, "Lightmap page (G.L batch)");
        ui.radio_value(&mut opts.surface_view, density, "Texel density");
        if matches!(opts.surface_view, SurfaceView::TexelDensity { .. }) {
            ui.label(format!("green = {} texels/m, red ×4, blue ÷4", c.density_ref));
        }
        ui.checkbox(&mut c.atlas.open, "Atlas pages, charts outlined (G)");
        ui.separator();

        ui.horizontal(|ui| {
            ui.radio_value(&mut c.orbit, false, "Fly");
            ui.radio_value(&mut c.orbit, true, "Orbit (O)");
        });
        if !c.camera_names.is_empty() {
            let name = |i: usize| format!("{i}: {}", c.camera_names[i]);
            egui::ComboBox::from_label("Camera (C)").selected_text(name(c.camera)).show_ui(ui, |ui| {
                for i in 0..c.camera_names.len() {
                    ui.selectable_value(&mut c.camera, i, name(i));
                }
            });
        }
        ui.separator();

        ui.horizontal(|ui| {
            ui.checkbox(&mut c.paused, "Pause (Space)");
            if ui.button("t = 0").clicked() {
                opts.time = 0.0;
            }
        });
        ui.label(format!("Scene time {:.2} s", opts.time));
        if ui.button("Screenshot (P)").clicked() {
            c.screenshot = true;
        }
        ui.label("Tab hides this panel");
    }
}

/// One checkbox per material layer (the paper's texture stages), grouped by material.
fn layer_switches(ui: &mut egui::Ui, opts: &mut RenderOptions, c: &Controls) {
    if c.layered.is_empty() {
        return;
    }
    egui::CollapsingHeader::new("Material layers").show(ui, |ui| {
        for (mi, name, labels) in &c.layered {
            ui.label(name);
            for (li, label) in labels.iter().enumerate() {
                let key = (*mi, li);
                let mut on = !opts.layers_off.contains(&key);
                if ui.checkbox(&mut on, format!("{}. {label}", li + 1)).changed() {
                    opts.layers_off.retain(|&k| k != key);
                    if !on {
                        opts.layers_off.push(key);
                    }
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_density_of_a_lightmapped_quad() {
        // A 2 m × 2 m quad over the whole of a 64×64 page: 32 texels per metre.
        let mut scene = Scene::default();
        let lightmap = Some(lumel_scene::LightmapRef { page: 0, intensity: 1.0 });
        scene.materials.push(lumel_scene::Material { lightmap, ..Default::default() });
        scene.lightmaps.push(lumel_scene::Lightmap {
            width: 64,
            height: 64,
            texels: vec![[1.0; 3]; 64 * 64],
            filter: LightmapFilter::Bilinear,
            ao: None,
            direction: None,
            encoded: None,
            shadowmask: None,
        });
        let p = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        scene.meshes.push(lumel_scene::Mesh {
            positions: p.iter().map(|&[x, z]| glam::Vec3::new(x, 0.0, z)).collect(),
            uv1: Some(p.iter().map(|&[x, z]| glam::Vec2::new(x, z) * 0.5).collect()),
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Default::default()
        });
        let d = mean_texel_density(&scene).expect("one lightmapped quad");
        assert!((d - 32.0).abs() < 1e-3, "{d}");
        scene.meshes[0].uv1 = None;
        assert_eq!(mean_texel_density(&scene), None);
    }
}
