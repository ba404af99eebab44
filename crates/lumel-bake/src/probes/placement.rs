//! Where the probes go: each volume cut into cells of about its spacing, a probe at each
//! cell's centre; all volumes spaced wider together when they would hold too many.

use super::settings::{ProbeSettings, DEFAULT_SPACING};
use glam::{UVec3, Vec3};
use lumel_scene::{ProbeGrid, ProbeVolume};

/// The grids of `volumes`; with none and `default` set, one over `bounds` (the still
/// geometry's box; without a spacing in `settings`, of at least [`MIN_CELLS`] cells along its
/// longest side), a flat axis given one spacing of height upwards or of thickness about it.
/// Every grid has at least one cell per axis; together they hold at most
/// `settings.max_probes` probes (or one per grid, if there are more grids than that).
pub fn grids(
    volumes: &[ProbeVolume],
    default: bool,
    bounds: Option<(Vec3, Vec3)>,
    settings: &ProbeSettings,
) -> Vec<ProbeGrid> {
    let mut boxes: Vec<(String, Vec3, Vec3, f32)> = volumes
        .iter()
        .map(|v| (v.name.clone(), v.min, v.max, v.spacing.or(settings.spacing).unwrap_or(DEFAULT_SPACING)))
        .collect();
    if volumes.is_empty() && default {
        if let Some((mut lo, mut hi)) = bounds {
            let longest = (hi - lo).max_element();
            let s = match settings.spacing {
                Some(s) => s,
                None if longest > 0.0 => DEFAULT_SPACING.min(longest / MIN_CELLS),
                None => DEFAULT_SPACING,
            };
            for a in 0..3 {
                if hi[a] - lo[a] < s {
                    if a == 1 {
                        hi[a] = lo[a] + s;
                    } else {
                        let c = 0.5 * (lo[a] + hi[a]);
                        (lo[a], hi[a]) = (c - 0.5 * s, c + 0.5 * s);
                    }
                }
            }
            boxes.push(("scene".into(), lo, hi, s));
        }
    }
    let counts = |scale: f32| -> Vec<UVec3> {
        boxes
            .iter()
            .map(|(_, lo, hi, s)| {
                let n = ((*hi - *lo) / (s * scale)).ceil();
                UVec3::new(axis(n.x), axis(n.y), axis(n.z))
            })
            .collect()
    };
    let total = |c: &[UVec3]| c.iter().map(|c| c.x as u64 * c.y as u64 * c.z as u64).sum::<u64>();
    let mut scale = 1.0f32;
    let mut c = counts(scale);
    while total(&c) > settings.max_probes.max(boxes.len()) as u64 && c.iter().any(|c| *c != UVec3::ONE) {
        scale *= (total(&c) as f32 / settings.max_probes.max(1) as f32).cbrt().max(1.05);
        c = counts(scale);
    }
    let mut first = 0;
    boxes
        .into_iter()
        .zip(c)
        .map(|((name, min, max, _), counts)| {
            let g = ProbeGrid { name, min, max, counts, first };
            first += g.len();
            g
        })
        .collect()
}

/// Cells along the longest side of the default volume, at the least: a scene smaller than
/// the spacing still gets probes about it.
pub const MIN_CELLS: f32 = 4.0;

/// Cells along an axis of `n` spacings (at least 1; NaN and overflow clamp).
fn axis(n: f32) -> u32 {
    if n.is_finite() {
        n.clamp(1.0, 4096.0) as u32
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_room_gets_cells_of_about_the_spacing_and_a_city_the_cap() {
        let s = ProbeSettings::default();
        let room = grids(&[], true, Some((Vec3::ZERO, Vec3::new(5.0, 3.0, 4.0))), &s);
        assert_eq!(room[0].counts, UVec3::new(5, 3, 4));
        assert_eq!(room[0].point(UVec3::ZERO), Vec3::splat(0.5));
        let city = grids(&[], true, Some((Vec3::ZERO, Vec3::new(500.0, 50.0, 500.0))), &s);
        let n = city[0].len();
        assert!(n <= s.max_probes && n > s.max_probes / 3, "{n}");
        let given = ProbeSettings { spacing: Some(0.3), ..Default::default() };
        assert_eq!(
            grids(&[], true, Some((Vec3::ZERO, Vec3::splat(0.55))), &given)[0].counts,
            UVec3::splat(2)
        );
        let floor = grids(&[], true, Some((Vec3::ZERO, Vec3::new(2.0, 0.0, 2.0))), &s);
        assert_eq!((floor[0].min.y, floor[0].max.y, floor[0].counts.y), (0.0, 0.5, 1));
        let cornell = grids(&[], true, Some((Vec3::ZERO, Vec3::splat(0.55))), &s);
        assert_eq!(cornell[0].counts, UVec3::splat(4));
        assert!(grids(&[], false, Some((Vec3::ZERO, Vec3::ONE)), &s).is_empty());
    }
}
