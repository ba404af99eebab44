//! Alpha-tested and translucent casters: MASK cards cast their texture's silhouette, BLEND
//! cards colour the light they pass, bounce rays pass through cut-outs, and base-colour
//! textures average over a ray's footprint.

use crate::bvh::{Bvh, Kernel, Ray};
use crate::geometry::{blend_transmittance, BlendShadows, SceneGeometry};
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{AlphaMode, Light, LightKind, Material, Mesh, Scene, Texture, TextureRef, UvTransform};

/// Texels per side of the silhouette texture.
const N: u32 = 16;

/// A square [-h, h]² at height `y`, facing +y, UV (x, z) ↦ ((x + h) / 2h, (z + h) / 2h).
fn card(h: f32, y: f32, material: usize) -> Mesh {
    let mut m = Mesh { name: "card".into(), material, ..Default::default() };
    for (x, z) in [(-h, -h), (h, -h), (h, h), (-h, h)] {
        m.positions.push(Vec3::new(x, y, z));
        m.normals.push(Vec3::Y);
        m.uv0.push(Vec2::new((x + h) / (2.0 * h), (z + h) / (2.0 * h)));
    }
    // Counter-clockwise seen from +y.
    m.indices = vec![0, 3, 2, 0, 2, 1];
    m
}

/// Alpha 255 inside a disc of radius 6 texels and in a bar along row 2, 0 elsewhere (RGB
/// varies so colour never stands in for alpha).
fn silhouette(x: u32, y: u32) -> bool {
    let (dx, dy) = (x as f32 + 0.5 - 8.0, y as f32 + 0.5 - 8.0);
    dx * dx + dy * dy < 36.0 || y == 2
}

fn silhouette_texture() -> Texture {
    let mut rgba8 = Vec::new();
    for y in 0..N {
        for x in 0..N {
            rgba8.extend([(x * 16) as u8, (y * 16) as u8, 90, if silhouette(x, y) { 255 } else { 0 }]);
        }
    }
    Texture { name: "leaves".into(), width: N, height: N, srgb: true, rgba8 }
}

fn textured(alpha_mode: AlphaMode, texture: usize) -> Material {
    Material {
        alpha_mode,
        base_color_texture: Some(TextureRef { texture, tex_coord: 0, transform: UvTransform::default() }),
        ..Default::default()
    }
}

fn sun() -> Light {
    Light { kind: LightKind::Directional, direction: Vec3::NEG_Y, intensity: 1000.0, ..Default::default() }
}

/// Ground at y = 0 (material 0, opaque) and a card at y = 1 (material 1).
fn card_scene(card_material: Material) -> Scene {
    Scene {
        meshes: vec![card(3.0, 0.0, 0), card(1.0, 1.0, 1)],
        materials: vec![Material::default(), card_material],
        textures: vec![silhouette_texture()],
        lights: vec![sun()],
        ..Default::default()
    }
}

/// Runs `f` on the scene's geometry with the scalar and the fastest kernel.
fn for_each_kernel(scene: &Scene, f: impl Fn(&SceneGeometry)) {
    for k in [Kernel::Scalar, Kernel::detect()] {
        let mut g = SceneGeometry::new(scene, 1e-4);
        g.bvh = std::mem::replace(&mut g.bvh, Bvh::build(&[])).with_kernel(k);
        assert_eq!(g.bvh.kernel(), k);
        f(&g);
    }
}

/// The shadow ray from ground point (x, z) towards the sun.
fn shadow_ray(g: &SceneGeometry, x: f32, z: f32) -> Ray {
    let l = -g.scene.lights[0].direction;
    Ray { origin: Vec3::new(x, 0.0, z) + l * g.eps, dir: l, tmax: g.far }
}

/// World (x, z) under the centre of texel (i, j) of the card.
fn under_texel(i: u32, j: u32) -> (f32, f32) {
    let c = |k: u32| -1.0 + 2.0 * (k as f32 + 0.5) / N as f32;
    (c(i), c(j))
}

#[test]
fn an_alpha_card_shadow_matches_the_texture_silhouette() {
    for_each_kernel(&card_scene(textured(AlphaMode::Mask(0.5), 0)), |g| {
        assert!(g.has_alpha());
        // The centre line (texel row 8), then every texel centre of the card.
        let line = (0..N).map(|i| (i, 8));
        let all = (0..N).flat_map(|j| (0..N).map(move |i| (i, j)));
        let mut lit = 0;
        for (i, j) in line.chain(all) {
            let (x, z) = under_texel(i, j);
            let want = if silhouette(i, j) { Vec3::ZERO } else { Vec3::ONE };
            assert_eq!(g.transmittance(&shadow_ray(g, x, z)), want, "texel ({i}, {j})");
            lit += !silhouette(i, j) as u32;
        }
        assert!(lit > 50 && lit < N * N - 50, "{lit}");
        // Past the card's edges the ground is lit.
        for x in [-1.2, 1.2] {
            assert_eq!(g.transmittance(&shadow_ray(g, x, 0.0)), Vec3::ONE);
        }
    });
}

#[test]
fn opaque_cards_block_everything_and_untextured_masks_follow_their_factor() {
    let opaque = card_scene(textured(AlphaMode::Opaque, 0));
    // Factor alpha × texture alpha against the cutoff: 0.6 ≥ 0.5 is solid, 0.6 < 0.7 is not.
    let factor = |w: f32, cutoff: f32| Material {
        base_color: Vec4::new(1.0, 1.0, 1.0, w),
        ..textured(AlphaMode::Mask(cutoff), 0)
    };
    let solid = card_scene(factor(0.6, 0.5));
    let faint = card_scene(factor(0.6, 0.7));
    let untextured = |w: f32| {
        card_scene(Material {
            base_color: Vec4::new(1.0, 1.0, 1.0, w),
            alpha_mode: AlphaMode::Mask(0.5),
            ..Default::default()
        })
    };
    let (plain_solid, plain_cut) = (untextured(0.5), untextured(0.49));
    for (scene, on_disc, off_disc) in [
        (&opaque, 0.0, 0.0),
        (&solid, 0.0, 1.0),
        (&faint, 1.0, 1.0),
        (&plain_solid, 0.0, 0.0),
        (&plain_cut, 1.0, 1.0),
    ] {
        for_each_kernel(scene, |g| {
            let (x, z) = under_texel(8, 8);
            assert_eq!(g.transmittance(&shadow_ray(g, x, z)), Vec3::splat(on_disc));
            let (x, z) = under_texel(0, 0);
            assert_eq!(g.transmittance(&shadow_ray(g, x, z)), Vec3::splat(off_disc));
        });
    }
    // An untextured mask at or above its cutoff is opaque: the plain queries serve it.
    assert!(!SceneGeometry::new(&plain_solid, 1e-4).has_alpha());
    assert!(!SceneGeometry::new(&opaque, 1e-4).has_alpha());
}

/// Ground plus one BLEND card per height, coverage 0.25, colour (1, 0.5, 0).
fn blend_scene(heights: &[f32]) -> Scene {
    let glass = Material {
        base_color: Vec4::new(1.0, 0.5, 0.0, 0.25),
        alpha_mode: AlphaMode::Blend,
        ..Default::default()
    };
    let mut meshes = vec![card(3.0, 0.0, 0)];
    meshes.extend(heights.iter().map(|&y| card(1.0, y, 1)));
    Scene { meshes, materials: vec![Material::default(), glass], lights: vec![sun()], ..Default::default() }
}

fn near3(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-6
}

#[test]
fn blend_cards_colour_the_light_and_stacked_cards_multiply() {
    // Coloured: T = (1 − α) + α·c = 0.75 + 0.25 (1, 0.5, 0) = (1, 0.875, 0.75).
    let one = Vec3::new(1.0, 0.875, 0.75);
    assert!(near3(blend_transmittance(BlendShadows::Coloured, 0.25, Vec3::new(1.0, 0.5, 0.0)), one));
    for (heights, want) in
        [(&[1.0][..], one), (&[1.0, 2.0][..], one * one), (&[2.0, 1.0, 1.5][..], one * one * one)]
    {
        for_each_kernel(&blend_scene(heights), |g| {
            assert_eq!(g.blend_shadows, BlendShadows::Coloured, "the default");
            let got = g.transmittance(&shadow_ray(g, 0.3, -0.2));
            assert!(near3(got, want), "{heights:?}: {got} vs {want}");
            assert_eq!(g.transmittance(&shadow_ray(g, 1.5, 0.0)), Vec3::ONE, "beside the cards");
        });
    }
    assert!(near3(one * one, Vec3::new(1.0, 0.765625, 0.5625)));
    // The other models, on two cards.
    let two = blend_scene(&[1.0, 2.0]);
    for (mode, want) in [(BlendShadows::Coverage, Vec3::splat(0.5625)), (BlendShadows::Opaque, Vec3::ZERO)] {
        let mut g = SceneGeometry::new(&two, 1e-4);
        g.blend_shadows = mode;
        assert!(near3(g.transmittance(&shadow_ray(&g, 0.3, -0.2)), want), "{mode:?}");
    }
    // An opaque card above the glass still blocks.
    let mut s = blend_scene(&[1.0]);
    s.meshes.push(card(1.0, 3.0, 0));
    for_each_kernel(&s, |g| assert_eq!(g.transmittance(&shadow_ray(g, 0.3, -0.2)), Vec3::ZERO));
}

#[test]
fn many_blend_layers_end_the_query_once_nothing_passes() {
    // 64 black layers of 1 − 0.25 = 0.75: 0.75⁶⁴ ≈ 1e-8 is below the cut-off, so exactly 0.
    let heights: Vec<f32> = (0..64).map(|i| 1.0 + i as f32 * 0.01).collect();
    let mut s = blend_scene(&heights);
    s.materials[1].base_color = Vec4::new(0.0, 0.0, 0.0, 0.25);
    for_each_kernel(&s, |g| assert_eq!(g.transmittance(&shadow_ray(g, 0.3, -0.2)), Vec3::ZERO));
}

#[test]
fn closest_hit_passes_through_cutouts_and_stops_at_solid_texels_and_blend() {
    let s = card_scene(textured(AlphaMode::Mask(0.5), 0));
    for_each_kernel(&s, |g| {
        let down = |(x, z): (f32, f32)| Ray { origin: Vec3::new(x, 2.0, z), dir: Vec3::NEG_Y, tmax: 10.0 };
        // A cut-out texel: the ground behind, 2 m down.
        let h = g.intersect(&down(under_texel(0, 0))).expect("ground");
        assert_eq!(h.mesh, 0);
        assert!((h.t - 2.0).abs() < 1e-5 && h.point.normal == Vec3::Y, "{h:?}");
        // A solid one: the card, 1 m down; its UV matches the texel.
        let h = g.intersect(&down(under_texel(8, 8))).expect("card");
        assert!(h.mesh == 1 && (h.t - 1.0).abs() < 1e-5, "{h:?}");
        assert!(g.shading.alpha(h.mesh, h.triangle, h.bary) == 1.0);
        // From below, through a cut-out, nothing above the card.
        let (x, z) = under_texel(0, 0);
        assert!(g.intersect(&Ray { origin: Vec3::new(x, 0.5, z), dir: Vec3::Y, tmax: 10.0 }).is_none());
    });
    // BLEND is a surface for bounce rays.
    for_each_kernel(&blend_scene(&[1.0]), |g| {
        let h = g.intersect(&Ray { origin: Vec3::new(0.3, 2.0, 0.1), dir: Vec3::NEG_Y, tmax: 10.0 }).unwrap();
        assert!(h.mesh == 1 && (h.t - 1.0).abs() < 1e-5);
        assert_eq!(g.shading.alpha(h.mesh, h.triangle, h.bary), 0.25);
    });
}

/// A card with a one-texel black/white checkerboard (sRGB 0 and 255: linear 0 and 1).
fn checker_scene(side: u32, scale: f32) -> Scene {
    let mut rgba8 = Vec::new();
    for y in 0..side {
        for x in 0..side {
            let v = if (x + y) % 2 == 0 { 255 } else { 0 };
            rgba8.extend([v, v, v, 255]);
        }
    }
    let tex = Texture { name: "checker".into(), width: side, height: side, srgb: true, rgba8 };
    let transform = UvTransform { scale: Vec2::splat(scale), ..Default::default() };
    let mat = Material {
        base_color_texture: Some(TextureRef { texture: 0, tex_coord: 0, transform }),
        ..Default::default()
    };
    Scene { meshes: vec![card(1.0, 0.0, 0)], materials: vec![mat], textures: vec![tex], ..Default::default() }
}

#[test]
fn footprint_averaged_albedo_is_the_texel_when_fine_and_the_mean_when_coarse() {
    let s = checker_scene(64, 1.0);
    let g = SceneGeometry::new(&s, 1e-4);
    let sh = &g.shading;
    // Barycentrics of a world point (x, z) on triangle 0 (vertices 0, 3, 2 of the card).
    let bary = |x: f32, z: f32| {
        let (u, v) = ((x + 1.0) / 2.0, (z + 1.0) / 2.0);
        [1.0 - v, v - u, u]
    };
    let texel = 2.0 / 64.0;
    let mut seen = [0, 0];
    for (i, j) in [(3, 40), (4, 40), (10, 60), (11, 60), (0, 63)] {
        let (x, z) = (-1.0 + (i as f32 + 0.5) * texel, -1.0 + (j as f32 + 0.5) * texel);
        let want = if (i + j) % 2 == 0 { 1.0 } else { 0.0 };
        seen[want as usize] += 1;
        let b = bary(x, z);
        for width in [0.0, 0.5 * texel, texel] {
            let a = sh.albedo_footprint(0, 0, b, width);
            assert!((a - Vec3::splat(want)).abs().max_element() < 1e-5, "({i}, {j}) w {width}: {a}");
        }
        assert_eq!(sh.albedo(0, 0, b), sh.albedo_footprint(0, 0, b, 0.0));
        // 8 texels and more across: the mean, 0.5.
        for width in [8.0 * texel, 0.5, 2.0, 100.0] {
            let a = sh.albedo_footprint(0, 0, b, width);
            assert!((a - Vec3::splat(0.5)).abs().max_element() < 0.005, "({i}, {j}) w {width}: {a}");
        }
    }
    assert!(seen[0] > 0 && seen[1] > 0);
    // Level of detail: log₂ of the texels spanned; tiling the texture twice adds one level.
    let t = s.materials[0].base_color_texture.unwrap();
    assert!((sh.texture_lod(&t, 0, 0, 4.0 * texel) - 2.0).abs() < 1e-4);
    assert_eq!(sh.texture_lod(&t, 0, 0, 0.5 * texel), 0.0);
    let tiled = checker_scene(64, 2.0);
    let gt = SceneGeometry::new(&tiled, 1e-4);
    let t2 = tiled.materials[0].base_color_texture.unwrap();
    assert!((gt.shading.texture_lod(&t2, 0, 1, 4.0 * texel) - 3.0).abs() < 1e-4);
}
