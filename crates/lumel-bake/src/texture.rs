//! Material textures as the baker reads them: linear RGBA, a box-filtered mip pyramid, bilinear
//! taps with wrap (glTF's REPEAT, the sampler default; `Texture` carries no sampler).
//!
//! Level 0 stays the scene's bytes, decoded per tap through a table; coarser levels are linear
//! f32, each texel the area-weighted mean of the texels of the level below it covers (exact
//! for odd sizes too, so every level keeps the texture's mean). Alpha is filtered like the
//! colours (straight, not premultiplied).

use glam::{Vec2, Vec4};
use lumel_scene::Texture;

pub struct MipTexture<'a> {
    width: u32,
    height: u32,
    rgba8: &'a [u8],
    /// Byte to linear value for the colour channels (sRGB decode or `b / 255`).
    decode: [f32; 256],
    /// Levels 1.. (level `k` is `max(1, size >> k)`), row-major.
    coarse: Vec<Level>,
}

struct Level {
    width: u32,
    height: u32,
    texels: Vec<Vec4>,
}

impl<'a> MipTexture<'a> {
    pub fn new(t: &'a Texture) -> Self {
        let srgb = |v: f32| if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) };
        let decode = std::array::from_fn(|b| {
            let v = b as f32 / 255.0;
            if t.srgb {
                srgb(v)
            } else {
                v
            }
        });
        let mut tex = Self { width: t.width, height: t.height, rgba8: &t.rgba8, decode, coarse: Vec::new() };
        if t.width == 0 || t.height == 0 || t.rgba8.len() < (t.width * t.height * 4) as usize {
            // Unreadable: one white texel, so factors pass unchanged.
            (tex.width, tex.height, tex.rgba8) = (1, 1, &[255; 4]);
            return tex;
        }
        let (mut w, mut h) = (t.width, t.height);
        while w > 1 || h > 1 {
            let next = downsample(w, h, |x, y| tex.texel(tex.coarse.len(), x, y));
            (w, h) = (next.width, next.height);
            tex.coarse.push(next);
        }
        tex
    }

    /// Number of levels, level 0 included.
    #[cfg(test)]
    pub fn levels(&self) -> usize {
        self.coarse.len() + 1
    }

    /// Size of level 0 in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Texel (x, y) of `level`, linear RGBA.
    #[inline]
    fn texel(&self, level: usize, x: u32, y: u32) -> Vec4 {
        if level == 0 {
            let i = 4 * (y * self.width + x) as usize;
            let b = &self.rgba8[i..i + 4];
            let d = |k: usize| self.decode[b[k] as usize];
            Vec4::new(d(0), d(1), d(2), b[3] as f32 / 255.0)
        } else {
            let l = &self.coarse[level - 1];
            l.texels[(y * l.width + x) as usize]
        }
    }

    fn level_size(&self, level: usize) -> (u32, u32) {
        match level {
            0 => (self.width, self.height),
            _ => (self.coarse[level - 1].width, self.coarse[level - 1].height),
        }
    }

    /// Bilinear tap of `level` at `uv`, wrapping (texel (x, y) has its centre at
    /// ((x+½)/W, (y+½)/H), so a tap at a texel centre returns that texel).
    pub fn bilinear(&self, level: usize, uv: Vec2) -> Vec4 {
        let level = level.min(self.coarse.len());
        let (w, h) = self.level_size(level);
        // Wrap first so large UVs keep their sub-texel precision.
        let axis = |c: f32, n: u32| {
            let p = (c - c.floor()) * n as f32 - 0.5;
            let p0 = p.floor();
            let i0 = (p0 as i64).rem_euclid(n as i64) as u32;
            (i0, (i0 + 1) % n, p - p0)
        };
        let (x0, x1, fx) = axis(uv.x, w);
        let (y0, y1, fy) = axis(uv.y, h);
        let row = |y| self.texel(level, x0, y).lerp(self.texel(level, x1, y), fx);
        row(y0).lerp(row(y1), fy)
    }

    /// Trilinear tap at level of detail `lod` (0 is level 0; clamped to the pyramid).
    pub fn trilinear(&self, uv: Vec2, lod: f32) -> Vec4 {
        let lod = lod.clamp(0.0, self.coarse.len() as f32);
        let l0 = lod.floor();
        let f = lod - l0;
        let a = self.bilinear(l0 as usize, uv);
        if f == 0.0 {
            a
        } else {
            a.lerp(self.bilinear(l0 as usize + 1, uv), f)
        }
    }
}

/// The next level of a `w` × `h` level read through `texel`: half size (at least 1), each
/// texel the area-weighted mean of the source texels it covers.
fn downsample(w: u32, h: u32, texel: impl Fn(u32, u32) -> Vec4) -> Level {
    let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
    // Along x first, then y (the box filter is separable).
    let mut rows = Vec::with_capacity((nw * h) as usize);
    for y in 0..h {
        for x in 0..nw {
            rows.push(cover(x, nw, w).map(|(i, k)| texel(i, y) * k).sum::<Vec4>());
        }
    }
    let mut texels = Vec::with_capacity((nw * nh) as usize);
    for y in 0..nh {
        for x in 0..nw {
            texels.push(cover(y, nh, h).map(|(j, k)| rows[(j * nw + x) as usize] * k).sum::<Vec4>());
        }
    }
    Level { width: nw, height: nh, texels }
}

/// Source texels under texel `i` of a row of `n` made from `m`, with their weights (sum 1).
fn cover(i: u32, n: u32, m: u32) -> impl Iterator<Item = (u32, f32)> {
    let s = m as f64 / n as f64;
    let (a, b) = (i as f64 * s, (i + 1) as f64 * s);
    (a.floor() as u32..(b.ceil() as u32).min(m)).map(move |j| {
        let overlap = b.min(j as f64 + 1.0) - a.max(j as f64);
        (j, (overlap.max(0.0) / s) as f32)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texture(w: u32, h: u32, srgb: bool, f: impl Fn(u32, u32) -> [u8; 4]) -> Texture {
        let rgba8 = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).flat_map(|(x, y)| f(x, y)).collect();
        Texture { name: "t".into(), width: w, height: h, srgb, rgba8 }
    }

    #[test]
    fn every_level_keeps_the_mean_and_the_top_is_one_texel() {
        // Odd sizes: the area weights must still cover every texel once.
        let t = texture(7, 3, false, |x, y| [(x * 30) as u8, (y * 100) as u8, ((x * y) % 5 * 50) as u8, 255]);
        let m = MipTexture::new(&t);
        assert_eq!(m.levels(), 3); // 7×3, 3×1, 1×1
        let mean = |level: usize| {
            let (w, h) = m.level_size(level);
            let sum: Vec4 =
                (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| m.texel(level, x, y)).sum();
            sum / (w * h) as f32
        };
        let want = mean(0);
        for l in 1..m.levels() {
            assert!((mean(l) - want).abs().max_element() < 1e-5, "level {l}: {} vs {want}", mean(l));
        }
        assert_eq!(m.level_size(m.levels() - 1), (1, 1));
    }

    #[test]
    fn bilinear_returns_texels_at_centres_blends_between_and_wraps() {
        let t = texture(4, 2, false, |x, y| [(x * 80) as u8, (y * 255) as u8, 0, 255]);
        let m = MipTexture::new(&t);
        let c = |x: f32, y: f32| Vec2::new((x + 0.5) / 4.0, (y + 0.5) / 2.0);
        assert_eq!(m.bilinear(0, c(2.0, 1.0)), Vec4::new(160.0 / 255.0, 1.0, 0.0, 1.0));
        // Half-way between texels 0 and 1, and across the wrap (texels 3 and 0).
        assert!((m.bilinear(0, c(0.5, 0.0)).x - 40.0 / 255.0).abs() < 1e-6);
        assert!((m.bilinear(0, c(3.5, 0.0)).x - 120.0 / 255.0).abs() < 1e-6);
        assert!((m.bilinear(0, c(-0.5, 0.0)).x - 120.0 / 255.0).abs() < 1e-6);
        // REPEAT: whole UV periods do not matter.
        assert!(
            (m.bilinear(0, c(2.0, 1.0) + Vec2::new(3.0, -5.0)) - m.bilinear(0, c(2.0, 1.0))).length() < 1e-5
        );
    }

    #[test]
    fn srgb_colour_is_decoded_and_alpha_is_not() {
        let t = texture(1, 1, true, |_, _| [188, 0, 255, 128]);
        let m = MipTexture::new(&t);
        let v = m.bilinear(0, Vec2::ZERO);
        assert!((v.x - 0.5).abs() < 3e-3 && v.y == 0.0 && v.z == 1.0, "{v}");
        assert_eq!(v.w, 128.0 / 255.0);
    }
}
