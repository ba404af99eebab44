//! Automatic exposure from the baked lightmaps, on the CPU (deterministic, no GPU).

use crate::color::{luminance, MIDDLE_GREY};
use crate::hdr_image::HdrImage;
use lumel_scene::Scene;
use std::f32::consts::PI;

/// Key-value exposure: `k · π / Ẽ`, with `k` = [`MIDDLE_GREY`] (0.18) and `Ẽ` the median
/// luminance (Rec.709) of the *lit* texels (luminance > 0) of the lightmap pages that
/// reflecting materials use, scaled by each material's `intensity`. So a white Lambertian
/// surface under the median irradiance — radiance Ẽ/π — is exposed to middle grey. Unused
/// gutter texels (exactly 0) and pages only black materials use (emitters) are skipped. If no
/// material references a page, every page counts. No lit texels (or no lightmaps) → 1.0.
pub fn auto_exposure(scene: &Scene) -> f32 {
    // Each page once, with the largest intensity any material applies to it.
    let mut intensity = vec![None::<f32>; scene.lightmaps.len()];
    // Materials that reflect nothing (an emitter's black base) do not show their page.
    let reflecting = scene.materials.iter().filter(|m| m.base_color.truncate().max_element() > 0.0);
    for r in reflecting.filter_map(|m| m.lightmap) {
        if let Some(slot) = intensity.get_mut(r.page) {
            *slot = Some(slot.map_or(r.intensity, |v: f32| v.max(r.intensity)));
        }
    }
    // A scene whose materials reference no page yet (e.g. straight from the baker): all pages.
    if intensity.iter().all(Option::is_none) {
        intensity.iter_mut().for_each(|k| *k = Some(1.0));
    }
    let lit: Vec<f32> = scene
        .lightmaps
        .iter()
        .zip(&intensity)
        .filter_map(|(lm, k)| k.map(|k| (lm, k)))
        .flat_map(|(lm, k)| lm.texels.iter().map(move |t| luminance(*t) * k))
        .collect();
    median_positive(lit).map_or(1.0, |m| MIDDLE_GREY * PI / m)
}

/// The median of the finite positive values, if any.
fn median_positive(mut v: Vec<f32>) -> Option<f32> {
    v.retain(|y| y.is_finite() && *y > 0.0);
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    Some(*v.select_nth_unstable_by(mid, f32::total_cmp).1)
}

/// Key-value exposure of a rendered image: `k / Ỹ`, with `k` = [`MIDDLE_GREY`] and `Ỹ` the
/// median luminance (Rec.709) of its pixels with radiance (luminance > 0). For comparisons
/// against a reference image: both sides exposed by the reference's own key, independent of
/// how either was lit or baked. No lit pixel → 1.0.
pub fn image_exposure(image: &HdrImage) -> f32 {
    let lit: Vec<f32> = image.pixels.iter().map(|p| luminance([p[0], p[1], p[2]])).collect();
    median_positive(lit).map_or(1.0, |m| MIDDLE_GREY / m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_exposure_maps_the_median_pixel_to_middle_grey() {
        let rgb = [[0.0; 3], [2.0; 3], [4.0; 3], [1000.0; 3]];
        let k = image_exposure(&HdrImage::from_rgb(2, 2, &rgb));
        assert!((k * 4.0 - MIDDLE_GREY).abs() < 1e-6, "{k}");
        assert_eq!(image_exposure(&HdrImage::from_rgb(1, 1, &[[0.0; 3]])), 1.0);
    }
    use lumel_scene::{Lightmap, LightmapFilter, LightmapRef, Material};

    #[test]
    fn median_texel_maps_to_middle_grey() {
        let mut lm = Lightmap::new(4, 1, LightmapFilter::Nearest);
        lm.texels = vec![[0.0; 3], [10.0; 3], [20.0; 3], [1000.0; 3]];
        let scene = Scene {
            lightmaps: vec![lm],
            materials: vec![Material {
                lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }),
                ..Default::default()
            }],
            ..Default::default()
        };
        // Lit texels 10, 20, 1000 → median 20.
        let k = auto_exposure(&scene);
        assert!((k * 20.0 / PI - MIDDLE_GREY).abs() < 1e-6);
        assert_eq!(auto_exposure(&Scene::default()), 1.0);
    }
}
