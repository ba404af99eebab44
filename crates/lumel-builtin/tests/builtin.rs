//! Built-in scenes: the published Cornell box data and the procedural cloister.

use glam::Vec3;
use lumel_builtin::UnknownBuiltin;
use lumel_builtin::{cloister, cornell};
use lumel_scene::{evaluate_layers, LayerInputs, LayerMask, LayerOp, LayerStage, MaskSource, MaterialLayer};
use lumel_scene::{LightKind, Mesh, Scene};

fn load(name: &str) -> Scene {
    lumel_builtin::load(name).unwrap()
}

fn triangles(m: &Mesh) -> impl Iterator<Item = [usize; 3]> + '_ {
    m.indices.chunks(3).map(|t| [t[0] as usize, t[1] as usize, t[2] as usize])
}

/// Unnormalised geometric normal (counter-clockwise winding).
fn cross(m: &Mesh, t: [usize; 3]) -> Vec3 {
    let p = t.map(|i| m.positions[i]);
    (p[1] - p[0]).cross(p[2] - p[0])
}

fn centroid(m: &Mesh, t: [usize; 3]) -> Vec3 {
    t.iter().map(|&i| m.positions[i]).sum::<Vec3>() / 3.0
}

/// Attribute arrays agree, indices in range, everything finite, normals unit, no zero-area
/// triangle, and every triangle wound counter-clockwise seen from where its normals point.
fn check_meshes(scene: &Scene) {
    for m in &scene.meshes {
        let n = m.positions.len();
        assert!(n > 0 && m.indices.len() % 3 == 0, "{}", m.name);
        assert_eq!(m.normals.len(), n, "{}", m.name);
        assert_eq!(m.uv0.len(), n, "{}", m.name);
        assert!(m.material < scene.materials.len(), "{}", m.name);
        assert!(m.indices.iter().all(|&i| (i as usize) < n), "{}: index out of range", m.name);
        assert!(m.positions.iter().all(|p| p.is_finite()), "{}: NaN position", m.name);
        assert!(m.uv0.iter().all(|uv| uv.is_finite()), "{}: NaN uv", m.name);
        for nrm in &m.normals {
            assert!((nrm.length() - 1.0).abs() < 1e-5, "{}: normal {nrm} not unit", m.name);
        }
        for t in triangles(m) {
            let g = cross(m, t);
            assert!(g.length() > 1e-8, "{}: zero-area triangle {t:?}", m.name);
            let nsum: Vec3 = t.iter().map(|&i| m.normals[i]).sum();
            assert!(g.dot(nsum) > 0.0, "{}: triangle {t:?} wound against its normals", m.name);
        }
    }
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

fn mesh<'a>(s: &'a Scene, name: &str) -> &'a Mesh {
    s.meshes.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no mesh {name}"))
}

#[test]
fn unknown_builtin_is_an_error() {
    match lumel_builtin::load("sponza") {
        Err(UnknownBuiltin { name, available }) => {
            assert_eq!(name, "sponza");
            assert!(available.contains("cornell") && available.contains("cloister"), "{available}");
        }
        other => panic!("expected UnknownBuiltin, got {other:?}"),
    }
    assert_eq!(lumel_builtin::NAMES, &["cornell", "cornell-points", "cloister", "cloister-night"]);
}

#[test]
fn cornell_geometry() {
    let s = load("cornell");
    check_meshes(&s);
    let names: Vec<&str> = s.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "floor",
            "ceiling",
            "back_wall",
            "left_wall_red",
            "right_wall_green",
            "short_block",
            "tall_block",
            "light"
        ]
    );
    // 2 per wall and floor, 8 for the ceiling around the light, 10 per block, 2 for the light.
    assert_eq!(s.triangle_count(), 38);
    let (lo, hi) = s.bounds().unwrap();
    assert!(close(lo, Vec3::ZERO, 1e-6), "{lo}");
    assert!(close(hi, Vec3::new(0.556, 0.5488, 0.5592), 1e-6), "{hi}");
    // A published vertex survives exactly (mm → m).
    assert!(mesh(&s, "tall_block").positions.iter().any(|p| close(*p, Vec3::new(0.423, 0.33, 0.247), 1e-6)));

    for m in &s.meshes {
        let block = m.name.ends_with("_block");
        let c = m.positions.iter().sum::<Vec3>() / m.positions.len() as f32;
        for t in triangles(m) {
            // Flat: every vertex carries the face's own normal.
            let g = cross(m, t).normalize();
            for &i in &t {
                assert!(close(m.normals[i], g, 1e-5), "{}: not flat", m.name);
            }
            let p = centroid(m, t);
            if block {
                assert!(g.dot(p - c) > 0.0, "{}: normal {g} not outward", m.name);
            } else {
                assert!(g.dot(cornell::INTERIOR - p) > 0.0, "{}: normal {g} not inward", m.name);
            }
        }
    }
    for n in &mesh(&s, "light").normals {
        assert!(close(*n, -Vec3::Y, 1e-6));
    }
    assert!(close(mesh(&s, "floor").normals[0], Vec3::Y, 1e-6));
    // The red wall's published corners are not coplanar: two triangles, two normals.
    let red = mesh(&s, "left_wall_red");
    assert_eq!(red.positions.len(), 6);
    assert!(red.normals[0].dot(red.normals[3]) < 1.0 - 1e-6);
}

#[test]
fn cornell_materials() {
    let s = load("cornell");
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["white", "red", "green", "light"]);
    let rgb = |i: usize| s.materials[i].base_color.truncate();
    assert_eq!(rgb(0), Vec3::new(0.725, 0.71, 0.68));
    assert_eq!(rgb(1), Vec3::new(0.63, 0.065, 0.05));
    assert_eq!(rgb(2), Vec3::new(0.14, 0.45, 0.091));
    assert_eq!(s.materials[3].emissive, Vec3::splat(10_000.0));
    let mat = |name: &str| s.materials[mesh(&s, name).material].name.as_str();
    assert_eq!(mat("left_wall_red"), "red");
    assert_eq!(mat("right_wall_green"), "green");
    assert_eq!(mat("tall_block"), "white");
    assert_eq!(mat("light"), "light");
    assert!(s.textures.is_empty());
}

#[test]
fn cornell_light_grid() {
    // The built-in box is lit by its emissive opening; the paper's point grid on request.
    let open = load("cornell");
    assert!(open.lights.is_empty());
    let light = &open.materials[open.meshes.iter().find(|m| m.name == "light").unwrap().material];
    assert_eq!(light.emissive, Vec3::splat(10_000.0));
    let s = cornell::scene(4);
    assert_eq!(s.lights.len(), 16);
    // L·A: 10 000 cd/m² over 0.130 × 0.105 m.
    let total: f32 = s.lights.iter().map(|l| l.intensity).sum();
    assert!((total - 136.5).abs() < 1e-3, "{total}");
    for l in &s.lights {
        assert_eq!(l.kind, LightKind::Point);
        assert_eq!(l.color, Vec3::ONE);
        assert!((l.intensity - 136.5 / 16.0).abs() < 1e-4);
        assert!((l.position.y - 0.5478).abs() < 1e-6, "{}", l.position);
        assert!(l.position.x > 0.213 && l.position.x < 0.343);
        assert!(l.position.z > 0.227 && l.position.z < 0.332);
    }
    // Cell centres: the first one is half a cell in from the corner.
    assert!(close(s.lights[0].position, Vec3::new(0.213 + 0.130 / 8.0, 0.5478, 0.227 + 0.105 / 8.0), 1e-6));
    let s2 = cornell::scene(2);
    assert_eq!(s2.lights.len(), 4);
    let total2: f32 = s2.lights.iter().map(|l| l.intensity).sum();
    assert!((total2 - 136.5).abs() < 1e-3);
}

#[test]
fn cornell_camera_sees_red_on_the_left() {
    let s = load("cornell");
    assert_eq!(s.cameras.len(), 1);
    let c = &s.cameras[0];
    assert!(close(c.position, Vec3::new(0.278, 0.273, -0.8), 1e-6));
    assert!(close(c.forward, Vec3::Z, 1e-6));
    assert_eq!(c.up, Vec3::Y);
    assert!((c.yfov.to_degrees() - 39.3077).abs() < 1e-3, "{}", c.yfov.to_degrees());
    // View-space x is the image's right: the photographs have red on the left.
    let view = c.view();
    let side = |name: &str| {
        let m = mesh(&s, name);
        let p = m.positions.iter().sum::<Vec3>() / m.positions.len() as f32;
        view.transform_point3(p).x
    };
    assert!(side("left_wall_red") < -0.2);
    assert!(side("right_wall_green") > 0.2);
    assert!(view.transform_point3(Vec3::new(0.278, 0.27, 0.28)).z < 0.0, "box in front of the camera");
}

#[test]
fn cloister_geometry() {
    let s = load("cloister");
    check_meshes(&s);
    let n = s.triangle_count();
    assert!(cloister::TRIANGLES.contains(&n), "{n} triangles");
    for name in
        ["floor", "wall", "stylobate", "pier", "spandrel", "arch", "column", "fountain", "ceiling", "roof"]
    {
        mesh(&s, name);
    }
    let (lo, hi) = s.bounds().unwrap();
    assert!(close(lo, Vec3::new(-9.6, 0.0, -9.6), 1e-4), "{lo}");
    assert!(close(hi, Vec3::new(6.9, 6.0, 6.9), 1e-4), "{hi}");
    // UVs in metres: the floor reads (x, z).
    let floor = mesh(&s, "floor");
    for (p, uv) in floor.positions.iter().zip(&floor.uv0) {
        assert!((uv.x - p.x).abs() < 1e-5 && (uv.y - p.z).abs() < 1e-5);
        assert_eq!(floor.normals[0], Vec3::Y);
    }
    // Columns are smooth: some shaft normal is neither axis-aligned nor vertical.
    let col = mesh(&s, "column");
    assert!(col.normals.iter().any(|n| n.y.abs() < 1e-6 && n.x.abs() > 0.3 && n.z.abs() > 0.3));
    // Four columns per arcade × 312 triangles each; ten arch rings of 128.
    assert_eq!(col.indices.len() / 3, 8 * 312);
    assert_eq!(mesh(&s, "arch").indices.len() / 3, 10 * 128);
    // One draw batch (and grid page) per material, each within a 64 × 64 cell grid.
    for (i, m) in s.materials.iter().enumerate() {
        let n: usize = s.meshes.iter().filter(|x| x.material == i).map(|x| x.indices.len() / 3).sum();
        assert!(n > 0 && n <= cloister::MAX_TRIANGLES_PER_MATERIAL, "{}: {n} triangles", m.name);
    }
}

#[test]
fn cloister_materials_lights_cameras() {
    let s = load("cloister");
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "sandstone",
            "limestone",
            "flagstones",
            "timber",
            "roof_tiles",
            "water",
            "car_paint",
            "car_glass",
            "tyres",
            "chrome",
            "stone_ball",
            "iron"
        ]
    );
    for m in &s.materials[..5] {
        let t = m.base_color_texture.expect("textured");
        assert!(t.texture < s.textures.len());
        assert!(t.transform.scale.x > 0.0 && t.transform.scale.x <= 1.0);
    }
    let mat = |name: &str| s.materials[mesh(&s, name).material].name.as_str();
    assert_eq!(mat("floor"), "flagstones");
    assert_eq!(mat("column"), "limestone");
    assert_eq!(mat("arch"), "limestone");
    assert_eq!(mat("wall"), "sandstone");

    assert!(s.lights.len() >= 3);
    let sun = s.lights.iter().find(|l| l.kind == LightKind::Directional).expect("a sun");
    assert_eq!(sun.intensity, cloister::SUN_LUX);
    let elevation = (-sun.direction.y).asin().to_degrees();
    assert!((elevation - 10.0).abs() < 1e-3, "{elevation}");
    assert!(sun.direction.z < 0.0, "sun from the south, into the north gallery");
    let lanterns: Vec<_> = s.lights.iter().filter(|l| l.kind == LightKind::Point).collect();
    assert_eq!(lanterns.len(), 4);
    let (lo, hi) = s.bounds().unwrap();
    for l in &lanterns {
        assert_eq!(l.intensity, 400.0);
        assert!(l.position.y > 0.0 && l.position.y < 4.5, "under the ceiling");
    }
    assert!(!s.cameras.is_empty());
    for c in &s.cameras {
        assert!(c.position.cmpgt(lo).all() && c.position.cmplt(hi).all());
        assert!((c.forward.length() - 1.0).abs() < 1e-5);
    }
    assert_eq!(s.cameras[0].name, "gallery");
}

fn luminance_std(t: &lumel_scene::Texture) -> f32 {
    let lum: Vec<f32> = t
        .rgba8
        .chunks(4)
        .map(|p| (0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32) / 255.0)
        .collect();
    let mean = lum.iter().sum::<f32>() / lum.len() as f32;
    (lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len() as f32).sqrt()
}

#[test]
fn cloister_textures_vary() {
    let s = load("cloister");
    // Five base textures, then the layers' ice, stains and rust, the water's normals, and the
    // billboards' smoke, explosion and tree sheets.
    assert_eq!(s.textures.len(), 12);
    let names: Vec<&str> = s.textures[9..].iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["smoke", "explosion", "tree"]);
    assert_eq!((s.textures[8].name.as_str(), s.textures[8].srgb), ("water-normals", false));
    for (i, t) in s.textures[..8].iter().enumerate() {
        assert!(t.srgb, "{}", t.name);
        assert!(t.width == 256 || t.width == 512);
        assert_eq!(t.width, t.height);
        assert_eq!(t.rgba8.len(), (t.width * t.height * 4) as usize);
        if i < 5 || t.name == "rust" {
            assert!(t.rgba8.chunks(4).all(|p| p[3] == 255), "{}", t.name);
        }
        // The stains' colour is a flat tint: their pattern is in alpha.
        let sd = luminance_std(t);
        assert!(sd > 0.02 || t.name == "stains", "{}: luminance sd {sd}", t.name);
    }
    // Ice and stains carry their patches in alpha: some texels clear, some mostly covered.
    for name in ["ice", "stains"] {
        let t = s.textures.iter().find(|t| t.name == name).expect(name);
        let alpha: Vec<u8> = t.rgba8.chunks(4).map(|p| p[3]).collect();
        let none = alpha.iter().filter(|&&a| a == 0).count();
        let most = alpha.iter().filter(|&&a| a >= 128).count();
        let n = alpha.len();
        assert!(none > n / 10 && most > n / 10, "{name}: {none} clear and {most} over half of {n}");
    }
}

#[test]
fn cloister_reflectors_probes_and_motion() {
    use lumel_builtin::reflectors::{BALL_ORBIT, BALL_PERIOD, BALL_RADIUS, WATER_LEVEL};
    let s = load("cloister");
    let m = |name: &str| s.materials.iter().find(|m| m.name == name).unwrap();
    assert!(m("water").normal_scroll.is_some() && m("water").normal_texture.is_some());
    assert!(
        m("water").reflectivity > 0.0 && m("car_paint").reflectivity > 0.0 && m("chrome").reflectivity > 0.5
    );
    // The water lies flat inside the basin, under its rim.
    let water = mesh(&s, "water");
    assert!(water.positions.iter().all(|p| (p.y - WATER_LEVEL).abs() < 1e-6));
    assert!(water.normals.iter().all(|n| n.distance(Vec3::Y) < 1e-5));
    // The normal map is tileable: its first and last columns differ as little as neighbours.
    let t = &s.textures[m("water").normal_texture.unwrap().texture];
    let px = |x: u32, y: u32| &t.rgba8[((y * t.width + x) * 4) as usize..][..3];
    let step = |a: &[u8], b: &[u8]| (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
    let wrap = (0..t.height).map(|y| step(px(0, y), px(t.width - 1, y))).max().unwrap();
    let inner = (0..t.height).map(|y| step(px(0, y), px(1, y))).max().unwrap();
    assert!(wrap <= inner + 2, "seam step {wrap} vs neighbour step {inner}");
    // Every probe excludes its reflector; the ball's is dynamic and the ball moves.
    let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["courtyard", "car", "ball"]);
    for p in &s.probes {
        let excluded = p.exclude.as_deref().unwrap();
        mesh(&s, excluded);
        assert_eq!(p.dynamic, excluded == "ball", "{}", p.name);
    }
    let motion = s.motion_of("ball").expect("the ball moves");
    assert_eq!(motion.period, BALL_PERIOD);
    let ball = mesh(&s, "ball");
    let centre =
        ball.positions.iter().copied().fold(Vec3::splat(f32::MIN), Vec3::max) - Vec3::splat(BALL_RADIUS);
    assert!((centre.y - BALL_RADIUS).abs() < 1e-4, "the ball rests on the ground");
    let half = motion.apply(ball, BALL_PERIOD / 2.0);
    let moved =
        half.positions.iter().copied().fold(Vec3::splat(f32::MIN), Vec3::max) - Vec3::splat(BALL_RADIUS);
    // Half a turn takes it across the fountain, 2 × orbit radius away.
    assert!((moved.distance(centre) - 2.0 * BALL_ORBIT).abs() < 0.02, "{centre} → {moved}");
    assert!(s.probes[2].position.distance(centre) < 0.02, "the ball's probe at its centre");
}

#[test]
fn cloister_night_is_lit_by_lamps_alone() {
    let day = load("cloister");
    let night = load("cloister-night");
    assert_eq!(night.meshes.len(), day.meshes.len());
    assert!(night.lights.iter().all(|l| l.kind == LightKind::Point));
    assert_eq!(night.lights.len(), 4 + 12);
    let (lo, hi) = night.bounds().unwrap();
    for l in &night.lights {
        assert!(l.position.cmpgt(lo).all() && l.position.cmplt(hi).all(), "{} at {}", l.name, l.position);
    }
    assert_eq!(night.sky, Some(lumel_scene::Sky::Uniform(cloister::NIGHT_SKY)));
}

#[test]
fn cloister_billboards() {
    use lumel_scene::{BillboardBlend, Orientation};
    let s = load("cloister");
    let names: Vec<&str> = s.billboards.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["brazier flames", "brazier smoke", "trees"]);
    for set in &s.billboards {
        assert_eq!(set.validate(s.textures.len()), Ok(()), "{}", set.name);
    }
    let (fire, smoke, trees) = (&s.billboards[0], &s.billboards[1], &s.billboards[2]);
    assert!(!fire.lit && fire.blend == BillboardBlend::Additive);
    assert!(smoke.lit && smoke.blend == BillboardBlend::Alpha && smoke.soft_distance > 0.0);
    assert!(trees.cast_shadows && trees.orientation == Orientation::Cylindrical(Vec3::Y));
    // The smoke rises from the brazier to under the gallery ceiling (4.5 m).
    let brazier = mesh(&s, "brazier");
    let top = brazier.positions.iter().map(|p| p.y).fold(0.0, f32::max);
    for b in &smoke.instances {
        assert!(b.position.y > top && b.position.y + b.size.y * 0.5 < 4.6, "{}", b.position);
    }
    // The sheets: smoke thins out frame by frame.
    let sheet = &s.textures[smoke.sheet];
    let cell = sheet.width / smoke.cols;
    let coverage = |k: u32| {
        let (x0, y0) = ((k % smoke.cols) * cell, (k / smoke.cols) * cell);
        let mut sum = 0u64;
        for y in y0..y0 + cell {
            for x in x0..x0 + cell {
                sum += sheet.rgba8[((y * sheet.width + x) * 4 + 3) as usize] as u64;
            }
        }
        sum
    };
    let (mid, late, last) = (coverage(32), coverage(48), coverage(62));
    assert!(mid > late && late > last && last < mid / 10, "smoke should thin out: {mid} {late} {last}");
}

#[test]
fn cloister_layers_use_the_weathering_textures() {
    let s = load("cloister");
    let m = |name: &str| s.materials.iter().find(|m| m.name == name).unwrap();
    for m in &s.materials {
        assert_eq!(m.validate_layers(s.textures.len()), Ok(()), "{}", m.name);
    }
    let ops: Vec<LayerOp> = m("limestone").layers.iter().map(|l| l.op).collect();
    assert_eq!(ops, [LayerOp::Modulate, LayerOp::LerpByMask, LayerOp::ReplaceByAlpha]);
    let tex = |l: &MaterialLayer| s.textures[l.texture.unwrap().texture].name.as_str();
    assert_eq!(tex(&m("limestone").layers[0]), "stains");
    assert_eq!(tex(&m("limestone").layers[1]), "rust");
    assert_eq!(tex(&m("limestone").layers[2]), "ice");
    assert_eq!(tex(&m("sandstone").layers[0]), "stains");
    assert_eq!(m("flagstones").layers[0].mask, LayerMask { source: MaskSource::Ao, invert: true });
    assert!(m("timber").layers.is_empty() && m("roof_tiles").layers.is_empty());
    // Ice at the fountain's foot: ice where its alpha is 1, stone where it is 0; none higher up.
    let (stone, ice) = (Vec3::new(0.5, 0.4, 0.2), Vec3::new(0.7, 0.8, 0.9));
    let layers = &m("limestone").layers[2..];
    for (alpha, h, want) in [(1.0, 0.2, ice), (0.0, 0.2, stone), (1.0, 2.0, stone)] {
        let sample = move |_: usize| ice.extend(alpha);
        let inputs = LayerInputs { sample: &sample, ..LayerInputs::at(Vec3::new(0.0, h, 0.0)) };
        let got = evaluate_layers(stone, layers, LayerStage::Surface, &inputs);
        assert!(close(got, want, 1e-6), "alpha {alpha} at {h} m: {got}");
    }
    // Rust only near the capitals' top.
    let rust = &m("limestone").layers[1..2];
    let at =
        |h: f32| evaluate_layers(stone, rust, LayerStage::Surface, &LayerInputs::at(Vec3::new(0.0, h, 0.0)));
    assert!(close(at(1.0), stone, 1e-6) && !close(at(2.7), stone, 1e-3));
}

#[test]
fn builtins_are_deterministic() {
    for name in lumel_builtin::NAMES {
        let (a, b) = (load(name), load(name));
        assert_eq!(a.meshes.len(), b.meshes.len());
        for (ma, mb) in a.meshes.iter().zip(&b.meshes) {
            let bits = |m: &Mesh| -> Vec<u32> {
                let f = m.positions.iter().chain(&m.normals).flat_map(|v| v.to_array());
                f.chain(m.uv0.iter().flat_map(|v| v.to_array())).map(f32::to_bits).collect()
            };
            assert_eq!(bits(ma), bits(mb), "{}", ma.name);
            assert_eq!(ma.indices, mb.indices);
        }
        for (ta, tb) in a.textures.iter().zip(&b.textures) {
            assert!(ta.rgba8 == tb.rgba8, "{}", ta.name);
        }
    }
}

/// Writes the cloister's textures as PNGs for looking at them:
/// `LUMEL_DUMP_DIR=dir cargo test -p lumel-builtin --test builtin -- --ignored dump`.
#[test]
#[ignore]
fn dump_cloister_textures() {
    let dir =
        std::env::var_os("LUMEL_DUMP_DIR").map(std::path::PathBuf::from).unwrap_or_else(std::env::temp_dir);
    std::fs::create_dir_all(&dir).unwrap();
    for t in &load("cloister").textures {
        let path = dir.join(format!("{}.png", t.name));
        image::save_buffer(&path, &t.rgba8, t.width, t.height, image::ColorType::Rgba8).unwrap();
        println!("{}", path.display());
    }
}

#[test]
fn normal_mapped_builtin_meshes_have_tangents() {
    let s = load("cloister");
    let water = mesh(&s, "water");
    let t = water.tangents.as_ref().expect("the water is normal-mapped: it needs tangents");
    assert_eq!(t.len(), water.positions.len());
    for (t, n) in t.iter().zip(&water.normals) {
        assert!((t.truncate().length() - 1.0).abs() < 1e-3 && t.truncate().dot(*n).abs() < 1e-3, "{t}");
    }
}

#[test]
fn no_builtin_scene_has_an_odd_value() {
    for name in lumel_builtin::NAMES {
        let scene = lumel_builtin::load(name).unwrap();
        let odd: Vec<String> = lumel_scene::lint::oddities(&scene).iter().map(|o| o.to_string()).collect();
        assert!(odd.is_empty(), "{name}: {odd:?}");
    }
}
