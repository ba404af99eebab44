//! The viewer's atlas window: one lightmap page as an image, its charts outlined
//! ([`lumel_atlas::chart_outline`]).

use lumel_atlas::chart_outline::{chart_outlines, outlined};
use lumel_scene::Scene;

/// Longest side of a page image; smaller pages are scaled up by a whole factor to reach it.
const DISPLAY_SIDE: u32 = 1024;

/// How many image pixels a texel of a `width` × `height` page takes.
pub fn display_scale(width: u32, height: u32) -> u32 {
    (DISPLAY_SIDE / width.max(height).max(1)).max(1)
}

/// Page `page` as a white Lambertian surface shows it (E · exposure / π, sRGB, clamped), each
/// texel `display_scale` pixels wide, with its charts outlined when `outlines`.
pub fn page_image(scene: &Scene, page: usize, exposure: f32, outlines: bool) -> Option<image::RgbaImage> {
    let lm = scene.lightmaps.get(page)?;
    let k = exposure / std::f32::consts::PI;
    let texels = image::RgbImage::from_fn(lm.width, lm.height, |x, y| {
        let e = lm.texels.get((y * lm.width + x) as usize).copied().unwrap_or_default();
        image::Rgb(e.map(|c| (lumel_scene::color::linear_to_srgb(c * k) * 255.0).round() as u8))
    });
    let edges = if outlines { chart_outlines(scene, page) } else { Vec::new() };
    let img = outlined(&texels, display_scale(lm.width, lm.height), &edges);
    Some(image::DynamicImage::ImageRgb8(img).to_rgba8())
}

/// The window's state: which page, outlines on, the texture egui shows.
#[derive(Default)]
pub struct AtlasWindow {
    /// The window is shown.
    pub open: bool,
    /// The page shown.
    pub page: usize,
    /// Chart outlines off.
    pub hide_outlines: bool,
    texture: Option<((usize, bool, u32), egui::TextureHandle)>,
}

impl AtlasWindow {
    /// Draws the window if open: a page picker, the outline switch and the page at `exposure`.
    pub fn show(&mut self, ctx: &egui::Context, scene: &Scene, exposure: f32) {
        let pages = scene.lightmaps.len();
        if !self.open || pages == 0 {
            return;
        }
        self.page = self.page.min(pages - 1);
        let mut open = self.open;
        let top_right = ctx.content_rect().right_top() + egui::vec2(-12.0, 12.0);
        let window = egui::Window::new("Atlas").open(&mut open).default_width(540.0);
        window.pivot(egui::Align2::RIGHT_TOP).default_pos(top_right).show(ctx, |ui| {
            ui.horizontal(|ui| {
                egui::ComboBox::from_label("Page").selected_text(self.page.to_string()).show_ui(ui, |ui| {
                    for p in 0..pages {
                        let lm = &scene.lightmaps[p];
                        ui.selectable_value(&mut self.page, p, format!("{p}: {}×{}", lm.width, lm.height));
                    }
                });
                let mut outlines = !self.hide_outlines;
                ui.checkbox(&mut outlines, "Chart outlines");
                self.hide_outlines = !outlines;
            });
            let want = (self.page, !self.hide_outlines, exposure.to_bits());
            if self.texture.as_ref().is_none_or(|(k, _)| *k != want) {
                self.texture = page_image(scene, self.page, exposure, !self.hide_outlines).map(|img| {
                    let size = [img.width() as usize, img.height() as usize];
                    let colour = egui::ColorImage::from_rgba_unmultiplied(size, img.as_raw());
                    (want, ctx.load_texture("atlas page", colour, egui::TextureOptions::NEAREST))
                });
            }
            if let Some((_, tex)) = &self.texture {
                let side = ui.available_width().clamp(128.0, 1024.0);
                let [w, h] = tex.size().map(|v| v as f32);
                ui.image((tex.id(), egui::vec2(side, side * h / w)));
            }
        });
        self.open = open;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};
    use lumel_atlas::chart_outline::OUTLINE;
    use lumel_scene::{Lightmap, LightmapFilter, LightmapRef, Material, Mesh};

    /// A 1×1 m quad, one chart over texels 0..4 × 1..7 of an 8×8 page, E = π·0.5.
    fn one_chart() -> Scene {
        let mut s = Scene::default();
        s.materials
            .push(Material { lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }), ..Default::default() });
        let mut lm = Lightmap::new(8, 8, LightmapFilter::Bilinear);
        lm.texels.fill([0.5 * std::f32::consts::PI; 3]);
        s.lightmaps.push(lm);
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        s.meshes.push(Mesh {
            positions: p.iter().map(|&[x, z]| Vec3::new(x, 0.0, z)).collect(),
            uv1: Some(p.iter().map(|&[u, v]| Vec2::new(0.5 * u, 0.125 + 0.75 * v)).collect()),
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Default::default()
        });
        s
    }

    #[test]
    fn the_page_image_shows_the_texels_and_yellow_outlines() {
        let s = one_chart();
        let img = page_image(&s, 0, 1.0, true).unwrap();
        let scale = display_scale(8, 8);
        assert_eq!((img.width(), img.height()), (8 * scale, 8 * scale));
        // E·exposure/π = 0.5 → sRGB 188.
        assert_eq!(img.get_pixel(2 * scale, 4 * scale).0, [188, 188, 188, 255]);
        let yellow = [OUTLINE[0], OUTLINE[1], OUTLINE[2], 255];
        assert_eq!(img.get_pixel(2 * scale, scale).0, yellow, "the chart's top edge");
        let plain = page_image(&s, 0, 1.0, false).unwrap();
        assert!(plain.pixels().all(|p| p.0 != yellow));
        // Exposure doubles E: 1.0 after the curve, clamped.
        assert_eq!(page_image(&s, 0, 2.0, false).unwrap().get_pixel(2 * scale, 4 * scale).0, [255; 4]);
    }
}
