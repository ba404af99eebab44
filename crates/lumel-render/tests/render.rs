//! Offscreen rendering on whatever adapter exists (lavapipe in CI). No adapter → these fail.

mod common;

use common::*;
use lumel_render::color::{expected_srgb8, lambert_radiance, srgb_to_linear};
use lumel_render::{auto_exposure, render_offscreen, RenderOptions, Renderer};
use lumel_scene::{AlphaMode, LightmapFilter, Material, TextureRef};
use std::collections::BTreeSet;
use std::f32::consts::PI;

fn renderer(scene: &lumel_scene::Scene) -> Renderer {
    let r = Renderer::new(scene).expect("a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers)");
    eprintln!("adapter: {} timestamps: {}", r.gpu().adapter_summary(), r.gpu().timestamps);
    r
}

#[test]
fn constant_lightmap_gives_tonemapped_radiance() {
    let c = SIZE / 2;
    for (e, exposure) in [(0.5 * PI, 1.0), (2.0 * PI, 1.0), (PI, 0.3), (100.0, 0.05)] {
        let scene = constant_scene(e);
        let opts = RenderOptions { exposure, ..Default::default() };
        let (img, _) = render_offscreen(&scene, &framing_camera(), SIZE, SIZE, &opts).expect("render");
        let want = expected_srgb8(lambert_radiance([1.0; 3], [e; 3]), exposure);
        assert_near(rgb(&img, c, c), want, &format!("E = {e}, exposure {exposure}"));
        assert_eq!(img.get_pixel(c, c)[3], 255);
    }
}

#[test]
fn nearest_gives_two_values_bilinear_a_gradient() {
    let mut scene = constant_scene(0.0);
    scene.lightmaps = vec![lightmap(2, 1, vec![[0.0; 3], [PI; 3]], LightmapFilter::Nearest)];
    let mut r = renderer(&scene);
    let cam = framing_camera();
    let opts = RenderOptions { exposure: 0.5, ..Default::default() };

    let (img, _) = r.render_image(&cam, SIZE, SIZE, &opts).unwrap();
    let values: Vec<[u8; 3]> =
        img.pixels().map(|p| [p[0], p[1], p[2]]).collect::<BTreeSet<_>>().into_iter().collect();
    let bright = expected_srgb8([1.0; 3], 0.5);
    assert_eq!(values.len(), 2, "nearest: only the two texel values, got {values:?}");
    assert_eq!(values[0], [0, 0, 0]);
    assert_near(values[1], bright, "bright texel");
    // Exactly half the image each: the texel boundary is at uv 0.5.
    for y in [0, c_row(), SIZE - 1] {
        for x in 0..SIZE {
            assert_eq!(rgb(&img, x, y) == [0, 0, 0], x < SIZE / 2, "pixel ({x}, {y})");
        }
    }

    let bilinear = RenderOptions { force_filter: Some(LightmapFilter::Bilinear), ..opts.clone() };
    let (img, _) = r.render_image(&cam, SIZE, SIZE, &bilinear).unwrap();
    let row: Vec<u8> = (0..SIZE).map(|x| img.get_pixel(x, c_row())[0]).collect();
    assert!(row.windows(2).all(|w| w[0] <= w[1]), "bilinear row must rise left to right: {row:?}");
    let distinct: BTreeSet<u8> = row.iter().copied().collect();
    assert!(distinct.len() > 15, "bilinear: expected a gradient, got {distinct:?}");
    // Clamp-to-edge: the outer quarters hold the texel values.
    assert_eq!(row[2], 0);
    assert_near(rgb(&img, SIZE - 3, c_row()), bright, "clamped right edge");

    // The page's own filter is honoured when not forced.
    scene.lightmaps[0].filter = LightmapFilter::Bilinear;
    r.set_scene(&scene).unwrap();
    let (img2, _) = r.render_image(&cam, SIZE, SIZE, &opts).unwrap();
    assert_eq!(img2, img);
}

fn c_row() -> u32 {
    SIZE / 2
}

#[test]
fn base_texture_times_lightmap_is_the_scaled_checker() {
    let (a, b) = ([255, 255, 255, 255], [128, 64, 200, 255]);
    let mut scene = constant_scene(PI);
    scene.textures = vec![checker_texture(a, b)];
    scene.materials[0].base_color = base_factor(1.0, 0.5, 1.0, 1.0);
    scene.materials[0].base_color_texture =
        Some(TextureRef { texture: 0, tex_coord: 0, transform: Default::default() });
    let e = 0.8 * PI;
    scene.lightmaps[0].texels = vec![[e; 3]; 16];
    let exposure = 0.5;
    let (img, _) = render_offscreen(
        &scene,
        &framing_camera(),
        SIZE,
        SIZE,
        &RenderOptions { exposure, ..Default::default() },
    )
    .unwrap();

    let albedo = |c: [u8; 4]| {
        [
            srgb_to_linear(c[0] as f32 / 255.0),
            0.5 * srgb_to_linear(c[1] as f32 / 255.0),
            srgb_to_linear(c[2] as f32 / 255.0),
        ]
    };
    let want = |c| expected_srgb8(lambert_radiance(albedo(c), [e; 3]), exposure);
    // Pixel centres at uv 0.25 / 0.75 are texel centres: no filtering blur.
    let (lo, hi) = (SIZE / 4, 3 * SIZE / 4);
    assert_near(rgb(&img, lo, lo), want(a), "texel (0,0)");
    assert_near(rgb(&img, hi, lo), want(b), "texel (1,0)");
    assert_near(rgb(&img, lo, hi), want(b), "texel (0,1)");
    assert_near(rgb(&img, hi, hi), want(a), "texel (1,1)");

    // Lightmap off: E = π, so the image is the checker itself (× factor, × exposure).
    let off = RenderOptions { exposure, lightmap: false, ..Default::default() };
    let (img, _) = render_offscreen(&scene, &framing_camera(), SIZE, SIZE, &off).unwrap();
    assert_near(rgb(&img, hi, lo), expected_srgb8(albedo(b), exposure), "unlit preview");
}

#[test]
fn material_without_lightmap_shows_base_colour() {
    let mut scene = constant_scene(0.0);
    scene.materials[0].lightmap = None;
    scene.materials[0].base_color = base_factor(0.2, 0.4, 0.6, 1.0);
    let (img, _) =
        render_offscreen(&scene, &framing_camera(), SIZE, SIZE, &RenderOptions::default()).unwrap();
    assert_near(rgb(&img, 33, 33), expected_srgb8([0.2, 0.4, 0.6], 1.0), "unlit material");
}

#[test]
fn emissive_adds_radiance() {
    let mut scene = constant_scene(0.0);
    scene.materials[0].emissive = glam::Vec3::new(0.3, 0.1, 0.0);
    let (img, _) =
        render_offscreen(&scene, &framing_camera(), SIZE, SIZE, &RenderOptions::default()).unwrap();
    assert_near(rgb(&img, 33, 33), expected_srgb8([0.3, 0.1, 0.0], 1.0), "emissive on a black lightmap");
}

#[test]
fn a_files_objects_draw_in_one_call_per_material() {
    let mut scene = constant_scene(PI);
    scene.materials.push(lit_material(0));
    // Three objects of a file (each from a node of its own), two of one material.
    let object = |m: lumel_scene::Mesh, node: usize| lumel_scene::Mesh {
        origin: Some(lumel_scene::Origin { node, primitive: 0 }),
        ..m
    };
    scene.meshes = vec![
        object(quad("a", 0, -1.0, -0.4, -1.0, 1.0, 0.0), 0),
        object(quad("b", 1, -0.3, 0.3, -1.0, 1.0, 0.0), 1),
        object(quad("c", 0, 0.4, 1.0, -1.0, 1.0, 0.0), 2),
    ];
    let opts = RenderOptions::default();
    let (merged, s) = renderer(&scene).render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_eq!((s.draw_calls, s.triangles), (2, 6));
    // The same picture as drawing each object on its own.
    scene.meshes.iter_mut().for_each(|m| m.origin = None);
    let (apart, s) = renderer(&scene).render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_eq!(s.draw_calls, 3);
    assert_eq!(merged.as_raw(), apart.as_raw());
}

#[test]
fn stats_count_one_draw_and_one_texture_bind_per_batch() {
    let mut scene = constant_scene(PI);
    // Three batches, two of them sharing a material: still one bind per batch.
    scene.materials.push(lit_material(0));
    scene.meshes = vec![
        quad("a", 0, -1.0, -0.4, -1.0, 1.0, 0.0),
        quad("b", 1, -0.3, 0.3, -1.0, 1.0, 0.0),
        quad("c", 0, 0.4, 1.0, -1.0, 1.0, 0.0),
    ];
    let mut r = renderer(&scene);
    let (_, s) = r.render_image(&framing_camera(), SIZE, SIZE, &RenderOptions::default()).unwrap();
    assert_eq!(s.draw_calls, 3);
    assert_eq!(s.texture_binds, 3);
    assert_eq!(s.triangles, 6);
    assert_eq!(s.fullscreen_draws, 1);
    assert!(s.cpu_ms > 0.0);
    if r.gpu().timestamps {
        let g = s.gpu_ms.expect("TIMESTAMP_QUERY is enabled, so GPU time must be reported");
        assert!((0.0..10_000.0).contains(&g), "gpu_ms {g}");
    } else {
        assert_eq!(s.gpu_ms, None);
    }
    eprintln!("stats: {s:?}");
}

#[test]
fn alpha_mask_discards_below_cutoff() {
    let clear = [0.0, 0.0, 1.0, 1.0];
    let opts = RenderOptions { clear_color: clear, ..Default::default() };
    let mut scene = constant_scene(0.5 * PI);
    scene.materials[0].alpha_mode = AlphaMode::Mask(0.5);
    scene.materials[0].base_color = base_factor(1.0, 1.0, 1.0, 0.3);
    let mut r = renderer(&scene);
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_eq!(rgb(&img, 33, 33), [0, 0, 255], "alpha 0.3 < cutoff 0.5 must be discarded");

    scene.materials[0].base_color.w = 0.7;
    r.set_scene(&scene).unwrap();
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_near(rgb(&img, 33, 33), expected_srgb8([0.5; 3], 1.0), "alpha 0.7 ≥ cutoff is kept");

    // Per-texel: a checker of opaque and transparent texels keeps only the opaque ones.
    scene.textures = vec![checker_texture([255, 255, 255, 255], [255, 255, 255, 0])];
    scene.materials[0].base_color.w = 1.0;
    scene.materials[0].base_color_texture =
        Some(TextureRef { texture: 0, tex_coord: 0, transform: Default::default() });
    r.set_scene(&scene).unwrap();
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    let (lo, hi) = (SIZE / 4, 3 * SIZE / 4);
    assert_near(rgb(&img, lo, lo), expected_srgb8([0.5; 3], 1.0), "opaque texel");
    assert_eq!(rgb(&img, hi, lo), [0, 0, 255], "transparent texel");
}

#[test]
fn back_faces_are_culled_unless_double_sided() {
    let opts = RenderOptions { clear_color: [0.0, 1.0, 0.0, 1.0], ..Default::default() };
    let mut scene = constant_scene(0.5 * PI);
    // Reverse the winding: the quad now faces away from the camera.
    scene.meshes[0].indices = vec![0, 2, 1, 0, 3, 2];
    let mut r = renderer(&scene);
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_eq!(rgb(&img, 33, 33), [0, 255, 0]);
    scene.materials[0].double_sided = true;
    r.set_scene(&scene).unwrap();
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_near(rgb(&img, 33, 33), expected_srgb8([0.5; 3], 1.0), "double-sided");
}

#[test]
fn uv_transform_and_odd_sizes_read_back_correctly() {
    // Width 61 needs row padding (61·4 = 244 → 256 bytes per row).
    let mut scene = constant_scene(PI);
    scene.textures = vec![checker_texture([255, 0, 0, 255], [0, 255, 0, 255])];
    // Offset by one texel: the checker swaps.
    let transform = lumel_scene::UvTransform { offset: glam::Vec2::new(0.5, 0.0), ..Default::default() };
    scene.materials[0].base_color_texture = Some(TextureRef { texture: 0, tex_coord: 0, transform });
    let opts = RenderOptions { exposure: 0.5, clear_color: [0.0, 0.0, 1.0, 1.0], ..Default::default() };
    let (img, _) = render_offscreen(&scene, &framing_camera(), 61, 37, &opts).unwrap();
    assert_eq!(img.dimensions(), (61, 37));
    // The quad spans columns 12..49; its top-left texel is centred near (21, 9).
    let p = rgb(&img, 21, 9);
    assert!(p[1] > 100 && p[0] < 40, "top-left shows the green texel after the offset: {p:?}");
    // Wider than tall: the quad leaves the side columns to the clear colour, up to the last
    // pixel of the last (padded) row.
    assert_eq!(rgb(&img, 60, 36), [0, 0, 255]);
    assert_eq!(rgb(&img, 0, 0), [0, 0, 255]);
    assert!(rgb(&img, 30, 18) != [0, 0, 255]);
}

#[test]
fn auto_exposure_maps_median_to_middle_grey() {
    let e = 40.0;
    let scene = constant_scene(e);
    let k = auto_exposure(&scene);
    assert!((k * e / PI - 0.18).abs() < 1e-6);
    let (img, _) = render_offscreen(
        &scene,
        &framing_camera(),
        SIZE,
        SIZE,
        &RenderOptions { exposure: k, ..Default::default() },
    )
    .unwrap();
    assert_near(rgb(&img, 33, 33), expected_srgb8([0.18; 3], 1.0), "middle grey");
}

#[test]
fn bad_scenes_are_errors_not_panics() {
    let mut scene = constant_scene(1.0);
    scene.materials[0].lightmap = Some(lumel_scene::LightmapRef { page: 7, intensity: 1.0 });
    let err = Renderer::new(&scene).err().expect("missing page must be an error");
    assert!(err.to_string().contains("lightmap page 7"), "{err}");

    let mut scene = constant_scene(1.0);
    scene.meshes[0].material = 3;
    assert!(Renderer::new(&scene).is_err());

    let scene = constant_scene(1.0);
    let mut r = renderer(&scene);
    assert!(r.render_image(&framing_camera(), 0, 10, &RenderOptions::default()).is_err());
    let _ = Material::default();
}

#[test]
fn empty_scene_renders_the_clear_colour() {
    let scene = lumel_scene::Scene::default();
    let opts = RenderOptions { clear_color: [1.0, 0.0, 0.0, 1.0], ..Default::default() };
    let (img, s) = render_offscreen(&scene, &scene.default_camera(), 8, 8, &opts).unwrap();
    assert_eq!(rgb(&img, 4, 4), [255, 0, 0]);
    assert_eq!(s.draw_calls, 0);
}

#[test]
fn hdr_readback_is_the_radiance_the_tone_map_reads() {
    // Left half E = 0, right half E = 2π (nearest): radiance 0 and 2·base; emissive adds 0.25.
    let mut scene = constant_scene(0.0);
    scene.lightmaps = vec![lightmap(2, 1, vec![[0.0; 3], [2.0 * PI; 3]], LightmapFilter::Nearest)];
    scene.materials[0].base_color = base_factor(0.5, 0.25, 1.0, 1.0);
    scene.materials[0].emissive = glam::Vec3::splat(0.25);
    let opts = RenderOptions { exposure: 0.7, ..Default::default() };
    let mut r = renderer(&scene);
    let (hdr, img, _) = r.render_hdr(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    assert_eq!((hdr.width, hdr.height, hdr.pixels.len()), (SIZE, SIZE, (SIZE * SIZE) as usize));
    let near =
        |got: [f32; 4], want: [f32; 4]| got.iter().zip(want).all(|(g, w)| (g - w).abs() <= 2e-3 * w.max(1.0));
    let (left, right) = (hdr.get(2, SIZE / 2), hdr.get(SIZE - 3, SIZE / 2));
    assert!(near(left, [0.25, 0.25, 0.25, 1.0]), "left {left:?}");
    assert!(near(right, [1.25, 0.75, 2.25, 1.0]), "right {right:?}");
    // The CPU tone map of the read-back radiance is the GPU's output (±1 for rounding).
    let cpu = hdr.tonemap(opts.exposure);
    let diff = lumel_render::compare::max_abs_diff(&img, &cpu);
    assert!(diff <= 1, "GPU and CPU tone maps differ by {diff}");
    // Box filter: 2×2 blocks averaged.
    let half = hdr.downsample(2);
    assert_eq!((half.width, half.height), (SIZE / 2, SIZE / 2));
    let block: Vec<[f32; 4]> = (0..4).map(|i| hdr.get(2 + i % 2, 2 + i / 2)).collect();
    let mean = |c: usize| block.iter().map(|p| p[c]).sum::<f32>() / 4.0;
    assert!((half.get(1, 1)[0] - mean(0)).abs() < 1e-6);
}

#[test]
fn the_ao_channel_multiplies_the_lightmap_by_its_strength() {
    // Left texel AO 0.2, right texel AO 1; E = π: radiance 1 unshaded.
    let mut scene = constant_scene(0.0);
    let mut lm = lightmap(2, 1, vec![[PI; 3], [PI; 3]], LightmapFilter::Nearest);
    lm.ao = Some(vec![0.2, 1.0]);
    scene.lightmaps = vec![lm];
    let mut r = renderer(&scene);
    let cam = framing_camera();
    let (left, right) = (SIZE / 4, 3 * SIZE / 4);
    for s in [0.0f32, 0.5, 1.0] {
        let opts = RenderOptions { exposure: 0.5, ao_strength: s, ..Default::default() };
        let (img, _) = r.render_image(&cam, SIZE, SIZE, &opts).unwrap();
        let k = 1.0 - s * (1.0 - 0.2);
        assert_near(rgb(&img, left, c_row()), expected_srgb8([k; 3], 0.5), &format!("AO 0.2, strength {s}"));
        assert_near(rgb(&img, right, c_row()), expected_srgb8([1.0; 3], 0.5), &format!("AO 1, strength {s}"));
    }
}
