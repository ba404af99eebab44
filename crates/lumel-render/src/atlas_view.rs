//! The viewer's atlas window: one lightmap page as an image, its charts outlined.
//!
//! Charts are recovered from the baked scene alone, so any .glb lumel wrote shows them: an
//! edge of a lightmapped triangle is a chart boundary when no other triangle of the same mesh
//! has an edge between the same two UV2 points (texel coordinates quantised to 1/256 texel,
//! so the cloned vertices of a seam inside a chart still join).

use glam::Vec2;
use lumel_scene::Scene;
use std::collections::HashMap;

/// Colour of chart outlines (sRGB): a yellow that no lightmap page of grey stone confuses.
pub const OUTLINE: [u8; 4] = [255, 214, 0, 255];

/// Longest side of a page image; smaller pages are scaled up by a whole factor to reach it.
const DISPLAY_SIDE: u32 = 1024;

/// A UV2 point in 1/256 texels.
type Key = (i64, i64);

/// The chart boundary edges of lightmap page `page`, in page UV ([0, 1]²).
pub fn chart_outlines(scene: &Scene, page: usize) -> Vec<[Vec2; 2]> {
    let Some(lm) = scene.lightmaps.get(page) else { return Vec::new() };
    let size = Vec2::new(lm.width as f32, lm.height as f32);
    let key = |uv: Vec2| {
        let t = (uv * size * 256.0).round();
        (t.x as i64, t.y as i64)
    };
    let mut edges = Vec::new();
    for mesh in &scene.meshes {
        let on_page = scene.materials.get(mesh.material).and_then(|m| m.lightmap).map(|r| r.page);
        let (Some(uv1), true) = (&mesh.uv1, on_page == Some(page)) else { continue };
        let mut count: HashMap<(Key, Key), (u32, [Vec2; 2])> = HashMap::new();
        for t in mesh.indices.chunks_exact(3) {
            let Some(uv) = [t[0], t[1], t[2]]
                .map(|i| uv1.get(i as usize).copied())
                .into_iter()
                .collect::<Option<Vec<_>>>()
            else {
                continue;
            };
            for (a, b) in [(uv[0], uv[1]), (uv[1], uv[2]), (uv[2], uv[0])] {
                let (ka, kb) = (key(a), key(b));
                if ka == kb {
                    continue;
                }
                let k = if ka < kb { (ka, kb) } else { (kb, ka) };
                count.entry(k).or_insert((0, [a, b])).0 += 1;
            }
        }
        edges.extend(count.into_values().filter(|(n, _)| *n == 1).map(|(_, e)| e));
    }
    edges
}

/// How many image pixels a texel of a `width` × `height` page takes.
pub fn display_scale(width: u32, height: u32) -> u32 {
    (DISPLAY_SIDE / width.max(height).max(1)).max(1)
}

/// Page `page` as a white Lambertian surface shows it (E · exposure / π, sRGB, clamped), each
/// texel `display_scale` pixels wide, with its charts outlined when `outlines`.
pub fn page_image(scene: &Scene, page: usize, exposure: f32, outlines: bool) -> Option<image::RgbaImage> {
    let lm = scene.lightmaps.get(page)?;
    let s = display_scale(lm.width, lm.height);
    let k = exposure / std::f32::consts::PI;
    let mut img = image::RgbaImage::from_fn(lm.width * s, lm.height * s, |x, y| {
        let e = lm.texels[((y / s) * lm.width + x / s) as usize];
        let c = e.map(|c| (crate::color::linear_to_srgb(c * k) * 255.0).round() as u8);
        image::Rgba([c[0], c[1], c[2], 255])
    });
    if outlines {
        let px = Vec2::new(img.width() as f32, img.height() as f32);
        for [a, b] in chart_outlines(scene, page) {
            draw_line(&mut img, a * px, b * px);
        }
    }
    Some(img)
}

/// A one-pixel line from `a` to `b` (pixel coordinates), clipped to the image.
fn draw_line(img: &mut image::RgbaImage, a: Vec2, b: Vec2) {
    let steps = (b - a).abs().max_element().ceil().max(1.0) as u32;
    for i in 0..=steps {
        let p = a.lerp(b, i as f32 / steps as f32);
        // Nudged so that a whole number the lerp rounds down still lands on its own pixel; a
        // point on the page's far edge belongs to the last pixel.
        let p = p + Vec2::splat(1e-3);
        let (x, y) = (p.x.min(img.width() as f32 - 0.5), p.y.min(img.height() as f32 - 0.5));
        if x >= 0.0 && y >= 0.0 {
            img.put_pixel(x as u32, y as u32, image::Rgba(OUTLINE));
        }
    }
}

/// The window's state: which page, outlines on, the texture egui shows.
#[derive(Default)]
pub struct AtlasWindow {
    pub open: bool,
    pub page: usize,
    pub hide_outlines: bool,
    texture: Option<((usize, bool, u32), egui::TextureHandle)>,
}

impl AtlasWindow {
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
    use glam::Vec3;
    use lumel_scene::{Lightmap, LightmapFilter, LightmapRef, Material, Mesh};

    /// Two 1×1 m quads, each a chart on its own half of an 8×8 page, E = π·0.5.
    fn two_charts() -> Scene {
        let mut s = Scene::default();
        s.materials
            .push(Material { lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }), ..Default::default() });
        s.lightmaps.push(Lightmap {
            width: 8,
            height: 8,
            texels: vec![[0.5 * std::f32::consts::PI; 3]; 64],
            filter: LightmapFilter::Bilinear,
            ao: None,
            direction: None,
            encoded: None,
        });
        for (x0, u0) in [(0.0, 0.0), (2.0, 0.5)] {
            let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
            s.meshes.push(Mesh {
                positions: p.iter().map(|&[x, z]| Vec3::new(x0 + x, 0.0, z)).collect(),
                // Texels 0..4 (or 4..8) across, 1..7 down.
                uv1: Some(p.iter().map(|&[u, v]| Vec2::new(u0 + 0.5 * u, 0.125 + 0.75 * v)).collect()),
                indices: vec![0, 1, 2, 0, 2, 3],
                ..Default::default()
            });
        }
        s
    }

    #[test]
    fn outlines_are_the_boundary_edges_of_each_chart() {
        let mut s = two_charts();
        let edges = chart_outlines(&s, 0);
        // Four sides per quad; the diagonal each quad's two triangles share is not an outline.
        assert_eq!(edges.len(), 8);
        assert!(edges.iter().all(|[a, b]| (a.x - b.x).abs() < 1e-6 || (a.y - b.y).abs() < 1e-6));
        // A seam inside a chart (its vertices cloned, UVs equal) still joins.
        let m = &mut s.meshes[0];
        m.positions.extend([m.positions[0], m.positions[2]]);
        let uv = m.uv1.as_mut().unwrap();
        uv.extend([uv[0], uv[2]]);
        m.indices = vec![0, 1, 2, 4, 5, 3];
        assert_eq!(chart_outlines(&s, 0).len(), 8);
        assert!(chart_outlines(&s, 1).is_empty());
    }

    #[test]
    fn the_page_image_shows_the_texels_and_yellow_outlines() {
        let s = two_charts();
        let img = page_image(&s, 0, 1.0, true).unwrap();
        let scale = display_scale(8, 8);
        assert_eq!((img.width(), img.height()), (8 * scale, 8 * scale));
        // E·exposure/π = 0.5 → sRGB 188.
        let inside = img.get_pixel(2 * scale, 4 * scale).0;
        assert_eq!(inside, [188, 188, 188, 255]);
        // The left chart's top edge runs along texel row 1; its left edge along column 0.
        assert_eq!(img.get_pixel(2 * scale, scale).0, OUTLINE);
        assert_eq!(img.get_pixel(0, 4 * scale).0, OUTLINE);
        // Row 0 lies outside both charts: no outline there.
        assert_eq!(img.get_pixel(2 * scale, scale / 2).0, [188, 188, 188, 255]);
        let plain = page_image(&s, 0, 1.0, false).unwrap();
        assert!(plain.pixels().all(|p| p.0 != OUTLINE));
        let outlined = img.pixels().filter(|p| p.0 == OUTLINE).count() as u32;
        // Two rectangles of 4 × 6 texels sharing a side: 2 · 20 − 6 texels of outline.
        let want = 34 * scale;
        assert!(outlined.abs_diff(want) <= 8, "{outlined} outline pixels, want about {want}");
    }
}
