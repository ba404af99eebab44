//! Chart outlines of a baked scene's lightmap pages, for the viewer's atlas window and the
//! bake report.
//!
//! Charts are recovered from the scene alone, so any .glb lumel wrote has them: an edge of a
//! lightmapped triangle is a chart boundary when no other triangle of the same mesh has an
//! edge between the same two UV2 points (texel coordinates quantised to 1/256 texel, so the
//! cloned vertices of a seam inside a chart still join).

use glam::Vec2;
use lumel_scene::Scene;
use std::collections::HashMap;

/// Colour of chart outlines (sRGB): a yellow that no lightmap page of grey stone confuses.
pub const OUTLINE: [u8; 3] = [255, 214, 0];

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

/// Calls `plot(x, y)` for each pixel of one-pixel lines along `edges` (page UV) on a
/// `width` × `height` image of the page, clipped to it.
pub fn outline_pixels(edges: &[[Vec2; 2]], width: u32, height: u32, mut plot: impl FnMut(u32, u32)) {
    let px = Vec2::new(width as f32, height as f32);
    for [a, b] in edges {
        let (a, b) = (*a * px, *b * px);
        let steps = (b - a).abs().max_element().ceil().clamp(1.0, 1e7) as u32;
        for i in 0..=steps {
            let p = a.lerp(b, i as f32 / steps as f32);
            // Nudged so that a whole number the lerp rounds down still lands on its own pixel;
            // a point on the page's far edge belongs to the last pixel.
            let p = p + Vec2::splat(1e-3);
            let (x, y) = (p.x.min(width as f32 - 0.5), p.y.min(height as f32 - 0.5));
            if x >= 0.0 && y >= 0.0 {
                plot(x as u32, y as u32);
            }
        }
    }
}

/// `img` (a page's texels, one pixel each) scaled up by the whole factor `scale`, with the
/// page's chart outlines drawn over it.
pub fn outlined(img: &image::RgbImage, scale: u32, edges: &[[Vec2; 2]]) -> image::RgbImage {
    let s = scale.max(1);
    let mut out =
        image::RgbImage::from_fn(img.width() * s, img.height() * s, |x, y| *img.get_pixel(x / s, y / s));
    let (w, h) = out.dimensions();
    outline_pixels(edges, w, h, |x, y| out.put_pixel(x, y, image::Rgb(OUTLINE)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use lumel_scene::{Lightmap, LightmapFilter, LightmapRef, Material, Mesh};

    /// Two 1×1 m quads, each a chart on its own half of an 8×8 page.
    fn two_charts() -> Scene {
        let mut s = Scene::default();
        s.materials
            .push(Material { lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }), ..Default::default() });
        s.lightmaps.push(Lightmap {
            width: 8,
            height: 8,
            texels: vec![[0.5; 3]; 64],
            filter: LightmapFilter::Bilinear,
            ao: None,
            direction: None,
            encoded: None,
            shadowmask: None,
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
    fn outlines_run_along_the_chart_sides_scaled_up() {
        let s = two_charts();
        let grey = image::RgbImage::from_pixel(8, 8, image::Rgb([100, 100, 100]));
        let scale = 16;
        let img = outlined(&grey, scale, &chart_outlines(&s, 0));
        assert_eq!(img.dimensions(), (8 * scale, 8 * scale));
        // The left chart's top edge runs along texel row 1; its left edge along column 0.
        assert_eq!(img.get_pixel(2 * scale, scale).0, OUTLINE);
        assert_eq!(img.get_pixel(0, 4 * scale).0, OUTLINE);
        // Row 0 lies outside both charts, and a chart's inside has no outline.
        assert_eq!(img.get_pixel(2 * scale, scale / 2).0, [100; 3]);
        assert_eq!(img.get_pixel(2 * scale + 3, 4 * scale + 3).0, [100; 3]);
        let outlined = img.pixels().filter(|p| p.0 == OUTLINE).count() as u32;
        // Two rectangles of 4 × 6 texels sharing a side: 2 · 20 − 6 texels of outline.
        let want = 34 * scale;
        assert!(outlined.abs_diff(want) <= 8, "{outlined} outline pixels, want about {want}");
    }
}
