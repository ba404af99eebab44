//! Procedural sprite sheets for billboards: a smoke puff growing and thinning (8 × 8 frames),
//! an explosion's fireball cooling into smoke (4 × 4), and a tree card (one frame, alpha).
//! Frames run left to right, top to bottom; colour is sRGB, alpha linear.

use super::procedural::{fbm, smoothstep, srgb_byte};
use glam::{Vec2, Vec3};
use lumel_scene::Texture;

/// Columns and rows of [`smoke`]'s sheet, one frame a cell.
pub const SMOKE_GRID: (u32, u32) = (8, 8);
/// Columns and rows of [`explosion`]'s sheet, one frame a cell.
pub const EXPLOSION_GRID: (u32, u32) = (4, 4);

/// Fills a `cols` × `rows` sheet of `cell`² frames from `f(frame, age 0..1, uv in the frame)`
/// → (linear RGB, alpha).
fn sheet(name: &str, cols: u32, rows: u32, cell: u32, f: impl Fn(u32, f32, Vec2) -> (Vec3, f32)) -> Texture {
    let (w, h) = (cols * cell, rows * cell);
    let frames = cols * rows;
    let mut rgba8 = vec![0u8; (w * h * 4) as usize];
    for y in 0..h {
        for x in 0..w {
            let k = (y / cell) * cols + x / cell;
            let uv =
                Vec2::new(((x % cell) as f32 + 0.5) / cell as f32, ((y % cell) as f32 + 0.5) / cell as f32);
            let (c, a) = f(k, k as f32 / (frames - 1).max(1) as f32, uv);
            let i = ((y * w + x) * 4) as usize;
            rgba8[i..i + 4].copy_from_slice(&[
                srgb_byte(c.x),
                srgb_byte(c.y),
                srgb_byte(c.z),
                (a.clamp(0.0, 1.0) * 255.0).round() as u8,
            ]);
        }
    }
    Texture { name: name.into(), width: w, height: h, srgb: true, rgba8 }
}

/// A billowing puff: density = a soft disc whose edge is broken by noise drifting up as it
/// ages; it grows from 45 % to 95 % of the frame and thins to nothing. Grey, to be lit.
pub fn smoke(cell: u32) -> Texture {
    let (cols, rows) = SMOKE_GRID;
    sheet("smoke", cols, rows, cell, |k, age, uv| {
        let p = (uv - Vec2::new(0.5, 0.55)) * 2.0;
        let radius = 0.45 + 0.5 * age;
        let n = fbm(uv.x * 0.999 + 0.13 * k as f32, uv.y + 0.6 * age, 3, 3, 4, 17);
        let r = p.length() / radius + 0.35 * n;
        let density = (1.0 - smoothstep(0.55, 1.0, r)) * (1.0 - age).powf(1.3);
        let shade = 0.55 + 0.15 * n - 0.1 * p.y;
        (Vec3::splat(shade), density)
    })
}

/// A fireball: white-yellow at first, cooling through orange to dark red smoke; colour is
/// premultiplied by coverage so the sheet suits additive blending.
pub fn explosion(cell: u32) -> Texture {
    let (cols, rows) = EXPLOSION_GRID;
    sheet("explosion", cols, rows, cell, |k, age, uv| {
        let p = (uv - 0.5) * 2.0;
        let radius = 0.35 + 0.6 * age.sqrt();
        let n = fbm(uv.x + 0.21 * k as f32, uv.y - 0.3 * age, 3, 3, 4, 29);
        let r = p.length() / radius + 0.3 * n;
        let cover = 1.0 - smoothstep(0.6, 1.0, r);
        let heat = (1.0 - age).powi(2) * (1.0 - 0.6 * r.clamp(0.0, 1.0));
        let hot = Vec3::new(1.0, 0.9, 0.6).lerp(Vec3::new(1.0, 0.35, 0.05), (1.0 - heat).clamp(0.0, 1.0));
        let colour = hot * heat.clamp(0.0, 1.0) + Vec3::splat(0.04) * (1.0 - heat);
        (colour * cover, cover * (1.0 - age))
    })
}

/// A broadleaf tree card: a trunk and a leafy crown, clusters of leaves cut out of the alpha.
pub fn tree(size: u32) -> Texture {
    sheet("tree", 1, 1, size, |_, _, uv| {
        // y down in the image: the trunk stands at the bottom centre.
        let (x, y) = (uv.x - 0.5, 1.0 - uv.y);
        let trunk_half = 0.035 + 0.02 * (1.0 - y);
        if y < 0.42 && x.abs() < trunk_half {
            let bark = 0.75 + 0.25 * fbm(uv.x * 4.0, uv.y, 2, 8, 2, 5);
            return (Vec3::new(0.16, 0.11, 0.07) * bark, 1.0);
        }
        let crown = Vec2::new(x / 0.46, (y - 0.64) / 0.34).length();
        let leaves = fbm(uv.x, uv.y, 8, 8, 3, 41);
        let inside = crown + 0.45 * leaves < 0.95;
        let tone = 0.7 + 0.3 * fbm(uv.x, uv.y, 3, 3, 2, 43);
        let green = Vec3::new(0.10, 0.20, 0.05).lerp(Vec3::new(0.22, 0.33, 0.09), (y - 0.3).clamp(0.0, 1.0));
        (green * tone, if inside { 1.0 } else { 0.0 })
    })
}
