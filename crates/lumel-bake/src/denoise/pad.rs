//! Padding of the empty texels of a page (those no triangle owns) from the charts around
//! them, so an image filter that reads a page as one picture sees no black gaps between
//! charts: a few rings of dilation (each empty texel next to filled ones takes their mean),
//! then push-pull for what is still empty (the mean of the filled texels of ever coarser
//! 2×2 blocks). Deterministic: sequential, in a fixed order.

/// Fills the texels of `image` (`width × height` RGB, row-major) where `known` is false: `rings`
/// rings of dilation over the 8 neighbours, then push-pull. Known texels are not changed. A
/// page with no known texel is left as it is.
pub fn pad(image: &mut [[f32; 3]], known: &[bool], width: usize, height: usize, rings: u32) {
    assert_eq!(image.len(), width * height, "one texel per pixel");
    assert_eq!(known.len(), width * height, "one flag per pixel");
    let mut filled = known.to_vec();
    for _ in 0..rings {
        if !dilate(image, &mut filled, width, height) {
            break;
        }
    }
    if filled.iter().any(|f| !f) && filled.iter().any(|f| *f) {
        push_pull(image, &filled, width, height);
    }
}

/// One ring: every empty texel with a filled neighbour takes their mean. False when nothing
/// was filled.
fn dilate(image: &mut [[f32; 3]], filled: &mut [bool], width: usize, height: usize) -> bool {
    let mut ring = Vec::new();
    for y in 0..height {
        for x in 0..width {
            if filled[y * width + x] {
                continue;
            }
            let (mut sum, mut n) = ([0.0f32; 3], 0u32);
            for (dx, dy) in NEIGHBOURS {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= width as i64 || ny >= height as i64 {
                    continue;
                }
                let j = ny as usize * width + nx as usize;
                if filled[j] {
                    (0..3).for_each(|c| sum[c] += image[j][c]);
                    n += 1;
                }
            }
            if n > 0 {
                ring.push((y * width + x, sum.map(|s| s / n as f32)));
            }
        }
    }
    for &(i, v) in &ring {
        image[i] = v;
        filled[i] = true;
    }
    !ring.is_empty()
}

const NEIGHBOURS: [(i64, i64); 8] = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];

/// One level of the pyramid: premultiplied sums and weights (≤ 1).
struct Level {
    width: usize,
    height: usize,
    sum: Vec<[f32; 3]>,
    weight: Vec<f32>,
}

/// Pull: halve the image until one texel is left, each texel the weighted mean of its 2×2
/// block; push: from the coarsest level down, a texel of weight w < 1 becomes
/// w·own + (1 − w)·parent.
fn push_pull(image: &mut [[f32; 3]], filled: &[bool], width: usize, height: usize) {
    let weight: Vec<f32> = filled.iter().map(|&f| if f { 1.0 } else { 0.0 }).collect();
    let sum = image.iter().zip(&weight).map(|(v, w)| v.map(|c| c * w)).collect();
    let mut levels = vec![Level { width, height, sum, weight }];
    while levels.last().is_some_and(|l| l.width > 1 || l.height > 1) {
        let l = levels.last().unwrap_or_else(|| unreachable!());
        let (w, h) = (l.width.div_ceil(2), l.height.div_ceil(2));
        let mut next = Level { width: w, height: h, sum: vec![[0.0; 3]; w * h], weight: vec![0.0; w * h] };
        for y in 0..l.height {
            for x in 0..l.width {
                let (i, j) = (y * l.width + x, (y / 2) * w + x / 2);
                (0..3).for_each(|c| next.sum[j][c] += l.sum[i][c]);
                next.weight[j] += l.weight[i];
            }
        }
        // Back to a mean (weight 1) wherever anything was known.
        for (s, wt) in next.sum.iter_mut().zip(next.weight.iter_mut()) {
            if *wt > 1.0 {
                *s = s.map(|c| c / *wt);
                *wt = 1.0;
            }
        }
        levels.push(next);
    }
    // Push: colour of each level as means, parent blended in where weight < 1.
    let mut parent: Option<(usize, Vec<[f32; 3]>)> = None;
    for l in levels.iter().rev() {
        let colour: Vec<[f32; 3]> = (0..l.width * l.height)
            .map(|i| {
                let (w, s) = (l.weight[i], l.sum[i]);
                let Some((pw, pc)) = &parent else {
                    return if w > 0.0 { s.map(|c| c / w) } else { [0.0; 3] };
                };
                let up = pc[(i / l.width / 2) * pw + (i % l.width) / 2];
                // s = w·own, so w·own + (1 − w)·up.
                [0, 1, 2].map(|c| s[c] + (1.0 - w) * up[c])
            })
            .collect();
        parent = Some((l.width, colour));
    }
    let (_, colour) = parent.unwrap_or_else(|| unreachable!());
    for (i, v) in image.iter_mut().enumerate() {
        if !filled[i] {
            *v = colour[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::pad;

    #[test]
    fn dilation_fills_a_gap_from_both_sides_and_push_pull_the_rest() {
        // 8 × 4: columns 0–1 known at 1, columns 4–5 known at 5, the rest empty.
        let (w, h) = (8, 4);
        let known: Vec<bool> = (0..w * h).map(|i| matches!(i % w, 0 | 1 | 4 | 5)).collect();
        let mut image: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                [if i % w < 2 {
                    1.0
                } else if known[i] {
                    5.0
                } else {
                    0.0
                }; 3]
            })
            .collect();
        pad(&mut image, &known, w, h, 1);
        let at = |x: usize| image[w + x][0];
        assert_eq!((at(0), at(1), at(4), at(5)), (1.0, 1.0, 5.0, 5.0), "known texels stay");
        assert_eq!((at(2), at(3)), (1.0, 5.0), "one ring: each side from its own chart");
        assert_eq!(at(6), 5.0, "the ring right of the second chart");
        assert!(at(7) > 1.0 && at(7) <= 5.0, "push-pull fills the last column: {}", at(7));
        assert!(image.iter().flatten().all(|v| v.is_finite() && *v > 0.0));
    }

    #[test]
    fn a_page_with_nothing_known_is_left_alone() {
        let mut image = vec![[0.0; 3]; 9];
        pad(&mut image, &[false; 9], 3, 3, 4);
        assert!(image.iter().flatten().all(|v| *v == 0.0));
    }
}
