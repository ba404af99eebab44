//! Procedural textures and layers for the paper's multi-texture materials (figures 11–12):
//! rubble stone, ice patches whose alpha guides a substitution, irregular ageing stains,
//! rust; and the layer stacks built from them ([`stone_with_ice`], [`ageing`],
//! [`dirt_in_crevices`]).
//!
//! Like [`super::procedural`], every texture tiles, is deterministic and covers
//! [`tile_metres`]; colour is sRGB-encoded, alpha linear.

use super::procedural::{fbm, rand, smoothstep, speckle, srgb_byte};
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{LayerMask, LayerOp, MaskSource, MaterialLayer, Texture, TextureRef, UvTransform};

/// Metres of surface one tile of each texture covers.
pub mod tile_metres {
    /// [`super::stone`].
    pub const STONE: f32 = 2.0;
    /// [`super::ice`].
    pub const ICE: f32 = 2.0;
    /// [`super::stains`].
    pub const STAINS: f32 = 2.0;
    /// [`super::rust`].
    pub const RUST: f32 = 1.0;
}

/// Names accepted as `builtin:NAME` textures (manifests).
pub const TEXTURES: &[&str] = &[
    "stone",
    "ice",
    "stains",
    "rust",
    "sandstone",
    "limestone",
    "flagstones",
    "timber",
    "roof-tiles",
    "water-normals",
    "smoke",
    "explosion",
    "tree",
];

/// A built-in texture by name, `size` texels square.
pub fn texture(name: &str, size: u32) -> Option<Texture> {
    use super::procedural as p;
    Some(match name {
        "stone" => stone(size),
        "ice" => ice(size),
        "stains" => stains(size),
        "rust" => rust(size),
        "sandstone" => p::sandstone_ashlar(size),
        "limestone" => p::limestone(size),
        "flagstones" => p::flagstones(size),
        "timber" => p::timber(size),
        "roof-tiles" => p::roof_tiles(size),
        "water-normals" => super::reflectors::water_normals(size),
        // Sprite sheets of `size`² (8 × 8 and 4 × 4 frames).
        "smoke" => super::flipbooks::smoke((size / 8).max(1)),
        "explosion" => super::flipbooks::explosion((size / 4).max(1)),
        "tree" => super::flipbooks::tree(size),
        _ => return None,
    })
}

/// Samples `f(u, v)` (linear RGB, alpha) at texel centres into an sRGB RGBA texture.
fn bake_rgba(name: &str, size: u32, f: impl Fn(f32, f32) -> Vec4) -> Texture {
    let mut rgba8 = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let c = f((x as f32 + 0.5) / size as f32, (y as f32 + 0.5) / size as f32);
            let a = (c.w.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            rgba8.extend([srgb_byte(c.x), srgb_byte(c.y), srgb_byte(c.z), a]);
        }
    }
    Texture { name: name.to_string(), width: size, height: size, srgb: true, rgba8 }
}

/// Tileable cellular noise, `cells` per side: distances (cell units) to the nearest and
/// second-nearest feature point, and the nearest one's cell id.
fn cellular(u: f32, v: f32, cells: i32, seed: u32) -> (f32, f32, i32) {
    let (x, y) = (u.rem_euclid(1.0) * cells as f32, v.rem_euclid(1.0) * cells as f32);
    let (cx, cy) = (x.floor() as i32, y.floor() as i32);
    let (mut f1, mut f2, mut id) = (f32::MAX, f32::MAX, 0);
    for j in -1..=1 {
        for i in -1..=1 {
            let (gx, gy) = ((cx + i).rem_euclid(cells), (cy + j).rem_euclid(cells));
            let px = (cx + i) as f32 + 0.15 + 0.7 * rand(gx, gy, seed);
            let py = (cy + j) as f32 + 0.15 + 0.7 * rand(gx, gy, seed + 1);
            let d = Vec2::new(px - x, py - y).length();
            if d < f1 {
                (f2, f1, id) = (f1, d, gy * cells + gx);
            } else if d < f2 {
                f2 = d;
            }
        }
    }
    (f1, f2, id)
}

/// Rubble masonry (the paper's stone wall): irregular grey-brown stones about 0.35 m across,
/// per-stone tone, mottling and grain, dark recessed mortar.
pub fn stone(size: u32) -> Texture {
    bake_rgba("stone", size, |u, v| {
        let wu = 0.02 * fbm(u, v, 8, 8, 3, 201);
        let wv = 0.02 * fbm(u, v, 8, 8, 3, 202);
        let (f1, f2, id) = cellular(u + wu, v + wv, 6, 203);
        let (r0, r1) = (rand(id, 0, 204), rand(id, 1, 204));
        let hue = Vec3::new(0.36, 0.33, 0.29).lerp(Vec3::new(0.42, 0.36, 0.28), r1);
        let mottle = fbm(u + r0, v, 5, 5, 4, 205);
        let grain = fbm(u, v, 96, 96, 2, 206);
        let speck = speckle(u, v, 256, 207) - 0.5;
        let stone = hue * (0.75 + 0.4 * r0) * (1.0 + 0.35 * mottle + 0.15 * grain + 0.15 * speck);
        // Darker towards the stone's edge, where it curves into the joint.
        let edge = smoothstep(0.0, 0.25, f2 - f1);
        let mortar = Vec3::new(0.12, 0.11, 0.10) * (1.0 + 0.5 * speck);
        mortar.lerp(stone * (0.7 + 0.3 * edge), smoothstep(0.04, 0.08, f2 - f1)).extend(1.0)
    })
}

/// Ice patches: pale blue-white frost with cracks and trapped bubbles; alpha 1 on the patches
/// (irregular, soft-edged, about 40 % of the surface) and 0 between them, so a
/// [`LayerOp::ReplaceByAlpha`] layer substitutes the ice only where it lies.
pub fn ice(size: u32) -> Texture {
    bake_rgba("ice", size, |u, v| {
        let patch = fbm(u, v, 3, 3, 5, 301) + 0.1 * fbm(u, v, 24, 24, 2, 302);
        let alpha = smoothstep(0.02, 0.12, patch);
        let frost = fbm(u, v, 12, 12, 4, 303);
        let (f1, f2, _) = cellular(u, v, 10, 304);
        let crack = 1.0 - 0.35 * (1.0 - smoothstep(0.0, 0.03, f2 - f1));
        let bubble = if speckle(u, v, 128, 305) > 0.97 { 1.12 } else { 1.0 };
        let c = Vec3::new(0.62, 0.74, 0.84).lerp(Vec3::new(0.85, 0.90, 0.95), 0.5 + 0.5 * frost);
        (c * crack * bubble).extend(alpha)
    })
}

/// Irregular ageing stains (figure 12): brown-grey tint in the colour, the blotches in alpha
/// (large soft patches, rain streaks running down v, small spots).
pub fn stains(size: u32) -> Texture {
    bake_rgba("stains", size, |u, v| {
        let blotch = smoothstep(0.0, 0.35, fbm(u, v, 4, 4, 5, 401));
        let streak =
            smoothstep(0.2, 0.6, fbm(u, v, 16, 2, 3, 402)) * smoothstep(0.1, 0.5, fbm(u, v, 2, 2, 2, 403));
        let spots = smoothstep(0.55, 0.75, fbm(u, v, 20, 20, 2, 404));
        let alpha = blotch.max(0.8 * streak).max(0.7 * spots);
        let tone = 0.55 + 0.15 * fbm(u, v, 8, 8, 3, 405);
        (Vec3::new(0.80, 0.70, 0.58) * tone).extend(alpha)
    })
}

/// Rust: orange-brown iron oxide, dark pitted scale, lighter powdery bloom.
pub fn rust(size: u32) -> Texture {
    bake_rgba("rust", size, |u, v| {
        let n = fbm(u, v, 6, 6, 5, 501);
        let scale = smoothstep(0.1, 0.4, fbm(u, v, 10, 10, 3, 502));
        let pit = if speckle(u, v, 256, 503) > 0.9 { 0.6 } else { 1.0 };
        let orange = Vec3::new(0.22, 0.07, 0.02).lerp(Vec3::new(0.36, 0.13, 0.04), 0.5 + 0.5 * n);
        let dark = Vec3::new(0.07, 0.03, 0.015);
        (orange.lerp(dark, 0.6 * scale) * pit).extend(1.0)
    })
}

/// A texture binding on metre UVs (TEXCOORD_0) for a texture covering `metres`.
pub fn metres_ref(texture: usize, metres: f32) -> TextureRef {
    TextureRef {
        texture,
        tex_coord: 0,
        transform: UvTransform { scale: Vec2::splat(1.0 / metres), ..Default::default() },
    }
}

/// Figure 11: ice over the stone, substituted where the ice texture's alpha says (`ice` is
/// the index of an [`ice`] texture), limited by `mask` (e.g. a height band).
pub fn stone_with_ice(ice: usize, mask: LayerMask) -> MaterialLayer {
    MaterialLayer {
        op: LayerOp::ReplaceByAlpha,
        texture: Some(metres_ref(ice, tile_metres::ICE)),
        mask,
        ..Default::default()
    }
}

/// Figure 12, first layer: irregular stains over the whole surface (Modulate by the
/// [`stains`] colour where its alpha lies).
pub fn stains_layer(stains: usize) -> MaterialLayer {
    MaterialLayer {
        op: LayerOp::Modulate,
        texture: Some(metres_ref(stains, tile_metres::STAINS)),
        mask: LayerMask { source: MaskSource::LayerAlpha, invert: false },
        ..Default::default()
    }
}

/// Figure 12, last layer: the [`rust`] texture lerped in over the height band
/// `(min, max, falloff)` along +Y, at `strength`.
pub fn rust_layer(rust: usize, (min, max, falloff): (f32, f32, f32), strength: f32) -> MaterialLayer {
    MaterialLayer {
        op: LayerOp::LerpByMask,
        texture: Some(metres_ref(rust, tile_metres::RUST)),
        mask: LayerMask {
            source: MaskSource::HeightBand { axis: Vec3::Y, min, max, falloff },
            invert: false,
        },
        strength,
        ..Default::default()
    }
}

/// Figure 12's ageing stack: stains, then rust at the top (`top` as in [`rust_layer`]).
pub fn ageing(stains: usize, rust: usize, top: (f32, f32, f32), rust_strength: f32) -> [MaterialLayer; 2] {
    [stains_layer(stains), rust_layer(rust, top, rust_strength)]
}

/// Dirt in crevices: Modulate by a dark earth colour where the baked AO says the surface is
/// occluded (mask AO inverted), at `strength`.
pub fn dirt_in_crevices(strength: f32) -> MaterialLayer {
    MaterialLayer {
        op: LayerOp::Modulate,
        factor: Vec4::new(0.30, 0.26, 0.21, 1.0),
        mask: LayerMask { source: MaskSource::Ao, invert: true },
        strength,
        ..Default::default()
    }
}
