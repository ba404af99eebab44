//! The viewer's pass toggles and atlas views: reflections or billboards switched off render
//! as the scene without them; the page view gives each lightmap page its own hue; the
//! density view is green at the reference density, red above and blue below; a material layer
//! switched off renders as the stack without it.

mod common;

use common::*;
use glam::{Vec2, Vec3, Vec4};
use lumel_render::{RenderOptions, Renderer, SurfaceView};
use lumel_scene::*;

fn render(scene: &Scene, opts: &RenderOptions) -> image::RgbaImage {
    let mut r = Renderer::new(scene).expect("a GPU adapter (lavapipe)");
    r.render_image(&framing_camera(), SIZE, SIZE, opts).unwrap().0
}

/// Largest per-channel difference, in 8-bit steps.
fn max_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

/// A white mirror filling the view, a red wall behind the camera that its probe sees.
fn mirror_scene(reflectivity: f32) -> Scene {
    let mut s = constant_scene(std::f32::consts::PI);
    s.materials[0].reflectivity = reflectivity;
    s.materials[0].roughness = 0.0;
    s.materials.push(Material { base_color: base_factor(1.0, 0.0, 0.0, 1.0), ..lit_material(0) });
    let mut wall = quad("wall", 1, -4.0, 4.0, -4.0, 4.0, 3.0);
    wall.indices = vec![0, 2, 1, 0, 3, 2];
    wall.normals = vec![Vec3::NEG_Z; 4];
    s.meshes.push(wall);
    s.probes.push(Probe {
        name: "mirror".into(),
        position: Vec3::new(0.0, 0.0, 1.0),
        size: 16,
        exclude: Some("quad".into()),
        ..Default::default()
    });
    s
}

#[test]
fn reflections_off_render_as_a_scene_without_reflective_materials() {
    let reflective = mirror_scene(1.0);
    let on = render(&reflective, &RenderOptions::default());
    let off = render(&reflective, &RenderOptions { reflections: false, ..Default::default() });
    let without = render(&mirror_scene(0.0), &RenderOptions::default());
    let centre = rgb(&on, SIZE / 2, SIZE / 2);
    assert!(centre[0] > 150 && centre[1] < 60, "the mirror shows the red wall: {centre:?}");
    assert!(max_diff(&on, &without) > 100, "the toggle must have something to remove");
    let d = max_diff(&off, &without);
    eprintln!("mirror {centre:?}; on vs none {}/255, off vs none {d}/255", max_diff(&on, &without));
    assert!(d <= 1, "reflections off vs none: {d}/255");
}

fn with_billboard(on: bool) -> Scene {
    let mut s = constant_scene(std::f32::consts::PI);
    s.textures.push(Texture {
        name: "sheet".into(),
        width: 1,
        height: 1,
        srgb: true,
        rgba8: vec![0, 0, 255, 255],
    });
    if on {
        s.billboards.push(BillboardSet {
            name: "one".into(),
            instances: vec![BillboardInstance {
                position: Vec3::new(0.0, 0.0, 0.5),
                size: Vec2::splat(0.8),
                rotation: 0.0,
                start: 0.0,
                light: None,
            }],
            ..Default::default()
        });
    }
    s
}

#[test]
fn billboards_off_render_as_a_scene_without_billboards() {
    let scene = with_billboard(true);
    let on = render(&scene, &RenderOptions::default());
    let off = render(&scene, &RenderOptions { billboards: false, ..Default::default() });
    let without = render(&with_billboard(false), &RenderOptions::default());
    let centre = rgb(&on, SIZE / 2, SIZE / 2);
    assert!(centre[2] > 150 && centre[0] < 60, "the billboard is drawn: {centre:?}");
    assert!(max_diff(&on, &without) > 100);
    let d = max_diff(&off, &without);
    eprintln!("billboard {centre:?}; on vs none {}/255, off vs none {d}/255", max_diff(&on, &without));
    assert!(d <= 1, "billboards off vs none: {d}/255");
}

#[test]
fn page_view_gives_each_lightmap_page_its_own_hue() {
    let mut s = constant_scene(std::f32::consts::PI);
    s.meshes = vec![quad("left", 0, -1.0, 0.0, -1.0, 1.0, 0.0), quad("right", 1, 0.0, 1.0, -1.0, 1.0, 0.0)];
    s.materials.push(lit_material(1));
    s.lightmaps.push(s.lightmaps[0].clone());
    let shaded = render(&s, &RenderOptions::default());
    let pages = render(&s, &RenderOptions { surface_view: SurfaceView::Batches, ..Default::default() });
    let (y, l, r) = (SIZE / 2, SIZE / 4, 3 * SIZE / 4);
    assert_eq!(rgb(&shaded, l, y), rgb(&shaded, r, y), "one white material, one light");
    let (a, b) = (rgb(&pages, l, y), rgb(&pages, r, y));
    let spread = |c: [u8; 3]| c.iter().max().unwrap() - c.iter().min().unwrap();
    assert!(spread(a) > 100 && spread(b) > 100, "saturated hues: {a:?} {b:?}");
    let d = (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap();
    eprintln!("page 0 {a:?}, page 1 {b:?}");
    assert!(d > 100, "pages 0 and 1 differ: {a:?} {b:?}");
    // Page 0's hue is red.
    assert!(a[0] > 200 && a[1] < 40 && a[2] < 40, "{a:?}");
}

#[test]
fn density_view_is_green_at_the_reference_red_above_blue_below() {
    // A 4×4 page over the 2 m quad: 2 texels per metre.
    let s = constant_scene(std::f32::consts::PI);
    let at = |density_ref| {
        let opts =
            RenderOptions { surface_view: SurfaceView::TexelDensity { density_ref }, ..Default::default() };
        rgb(&render(&s, &opts), SIZE / 2, SIZE / 2)
    };
    let (green, red, blue) = (at(2), at(1), at(8));
    eprintln!("density = ref {green:?}, 2× {red:?}, ¼ {blue:?}");
    assert!(green[1] > 200 && green[0] < 40 && green[2] < 40, "at the reference: {green:?}");
    assert!(red[0] > green[0] + 100 && red[2] < 40, "2× the reference: {red:?}");
    assert!(blue[2] > 200 && blue[0] < 40 && blue[1] < 40, "a quarter of it: {blue:?}");
}

fn layered(layers: &[Vec4]) -> Scene {
    let mut s = constant_scene(std::f32::consts::PI);
    s.materials[0].layers = layers
        .iter()
        .map(|&factor| MaterialLayer { op: LayerOp::Modulate, factor, ..Default::default() })
        .collect();
    s
}

#[test]
fn a_layer_switched_off_renders_as_the_stack_without_it() {
    let (red, warm) = (Vec4::new(1.0, 0.0, 0.0, 1.0), Vec4::new(1.0, 1.0, 0.5, 1.0));
    let scene = layered(&[red, warm]);
    let on = render(&scene, &RenderOptions::default());
    let off = RenderOptions { layers_off: vec![(0, 0)], ..Default::default() };
    let first_off = render(&scene, &off);
    let without_first = render(&layered(&[warm]), &RenderOptions::default());
    let both_off = render(&scene, &RenderOptions { layers_off: vec![(0, 0), (0, 1)], ..Default::default() });
    let bare = render(&layered(&[]), &RenderOptions::default());
    let (c_on, c_off) = (rgb(&on, SIZE / 2, SIZE / 2), rgb(&first_off, SIZE / 2, SIZE / 2));
    eprintln!("both layers {c_on:?}, first off {c_off:?}");
    assert!(c_on[1] < 60 && c_on[0] > 150, "the red layer is on: {c_on:?}");
    assert!(c_off[1] > 150 && c_off[2] < c_off[1], "the warm layer alone: {c_off:?}");
    assert_eq!(max_diff(&first_off, &without_first), 0);
    assert_eq!(max_diff(&both_off, &bare), 0);
    // Layers of another material, or past the stack, switch nothing.
    let elsewhere = render(&scene, &RenderOptions { layers_off: vec![(1, 0), (0, 7)], ..Default::default() });
    assert_eq!(max_diff(&elsewhere, &on), 0);
}

#[test]
fn one_renderer_switches_layers_off_and_back_on() {
    let scene = layered(&[Vec4::new(0.2, 1.0, 1.0, 1.0)]);
    let mut r = Renderer::new(&scene).unwrap();
    let mut shot = |layers_off: Vec<(usize, usize)>| {
        let opts = RenderOptions { layers_off, ..Default::default() };
        rgb(&r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap().0, SIZE / 2, SIZE / 2)
    };
    let (a, b, c) = (shot(vec![]), shot(vec![(0, 0)]), shot(vec![]));
    eprintln!("on {a:?}, off {b:?}, on again {c:?}");
    assert!(b[0] > a[0] + 100, "{a:?} → {b:?}");
    assert_eq!(a, c);
}

/// The mirror scene with a blue billboard behind the camera, in front of the red wall its
/// static probe sees, and a darkening layer on the wall.
fn mirror_with(billboard: bool, wall_layer: bool) -> Scene {
    let mut s = mirror_scene(1.0);
    let sheet = with_billboard(billboard);
    s.textures.extend(sheet.textures);
    s.billboards = sheet.billboards;
    for set in &mut s.billboards {
        set.instances[0].position = Vec3::new(0.0, 0.0, 2.5);
        set.instances[0].size = Vec2::splat(1.5);
    }
    if wall_layer {
        let factor = Vec4::new(0.2, 1.0, 1.0, 1.0);
        s.materials[1].layers = vec![MaterialLayer { op: LayerOp::Modulate, factor, ..Default::default() }];
    }
    s
}

#[test]
fn static_probes_follow_the_billboard_and_layer_switches() {
    let mut r = Renderer::new(&mirror_with(true, true)).unwrap();
    let mut shot = |opts: RenderOptions| r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap().0;
    let on = shot(RenderOptions::default());
    let no_billboards = shot(RenderOptions { billboards: false, ..Default::default() });
    let no_layer = shot(RenderOptions { billboards: false, layers_off: vec![(1, 0)], ..Default::default() });
    let on_again = shot(RenderOptions::default());
    let c = |img: &image::RgbaImage| rgb(img, SIZE / 2, SIZE / 2);
    eprintln!(
        "mirror: on {:?}, billboards off {:?}, layer off too {:?}",
        c(&on),
        c(&no_billboards),
        c(&no_layer)
    );
    assert!(c(&on)[2] > 150 && c(&on)[0] < 60, "the mirror shows the billboard: {:?}", c(&on));
    assert!(c(&no_layer)[0] > 150 && c(&no_layer)[2] < 60, "the bare red wall: {:?}", c(&no_layer));
    assert_eq!(max_diff(&no_billboards, &render(&mirror_with(false, true), &RenderOptions::default())), 0);
    assert_eq!(max_diff(&no_layer, &render(&mirror_with(false, false), &RenderOptions::default())), 0);
    assert_eq!(max_diff(&on_again, &on), 0, "switched back on, the probe captures them again");
}
