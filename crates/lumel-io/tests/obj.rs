//! OBJ + MTL import: materials, textures relative to the MTL, corner splitting, errors.

use glam::{Vec2, Vec3, Vec4};
use lumel_io::obj;
use lumel_scene::AlphaMode;
use std::path::{Path, PathBuf};

const OBJ: &str = "\
# quad with a textured material, triangle with a translucent one
mtllib mats/room.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.5 0.25
vn 0 0 1
vn 0 1 0
o wall
usemtl checker
f 1/1/1 2/2/1 3/3/1 4/4/1
o glass
usemtl glass
f 1/5/2 2/2/2 5/1/2
";

const MTL: &str = "\
newmtl checker
Kd 1 1 1
map_Kd checker.png
newmtl glass
Kd 0.8 0.1 0.1
d 0.5
Ke 0 0.5 2
";

fn write(dir: &Path, obj: &str, mtl: Option<&str>, texture: bool) -> PathBuf {
    std::fs::create_dir_all(dir.join("mats")).unwrap();
    if let Some(mtl) = mtl {
        std::fs::write(dir.join("mats/room.mtl"), mtl).unwrap();
    }
    if texture {
        let img = image::RgbaImage::from_fn(2, 3, |x, y| image::Rgba([x as u8 * 100, y as u8 * 50, 7, 255]));
        img.save(dir.join("mats/checker.png")).unwrap();
    }
    let path = dir.join("room.obj");
    std::fs::write(&path, obj).unwrap();
    path
}

fn err(path: &Path) -> String {
    let text = obj::load(path).expect_err("load should fail").to_string();
    assert!(text.contains("room.obj"), "error does not name the file: {text}");
    text
}

#[test]
fn obj_with_mtl_and_texture() {
    let dir = tempfile::tempdir().unwrap();
    let scene = obj::load(&write(dir.path(), OBJ, Some(MTL), true)).unwrap();
    assert_eq!(scene.name, "room");
    assert_eq!(scene.meshes.len(), 2);
    let (wall, glass) = (&scene.meshes[0], &scene.meshes[1]);
    assert_eq!((wall.name.as_str(), glass.name.as_str()), ("wall", "glass"));
    assert_eq!(wall.indices.len() / 3, 2, "quad face → 2 triangles");
    assert_eq!(glass.indices.len() / 3, 1);
    assert_eq!(scene.triangle_count(), 3);
    assert!(scene.lights.is_empty() && scene.cameras.is_empty());

    let checker = &scene.materials[wall.material];
    assert_eq!(checker.name, "checker");
    let t = &scene.textures[checker.base_color_texture.unwrap().texture];
    assert_eq!((t.width, t.height, t.srgb), (2, 3, true));
    assert_eq!(&t.rgba8[4..8], &[100, 0, 7, 255], "pixel (1, 0)");
    assert_eq!(checker.alpha_mode, AlphaMode::Opaque);

    let glass_mat = &scene.materials[glass.material];
    assert_eq!(glass_mat.base_color, Vec4::new(0.8, 0.1, 0.1, 0.5));
    assert_eq!(glass_mat.alpha_mode, AlphaMode::Blend);
    assert_eq!(glass_mat.emissive, Vec3::new(0.0, 0.5, 2.0));
    assert!(glass_mat.base_color_texture.is_none());

    // OBJ v runs up, ours runs down the image.
    assert_eq!(wall.uv0[0], Vec2::new(0.0, 1.0));
    assert_eq!(wall.uv0[2], Vec2::new(1.0, 0.0));
    assert_eq!(glass.uv0[0], Vec2::new(0.5, 0.75));
    assert!(wall.normals.iter().all(|&n| n == Vec3::Z));
    assert!(wall.uv1.is_none());
}

#[test]
fn corners_with_different_uvs_become_separate_vertices() {
    let dir = tempfile::tempdir().unwrap();
    // Two triangles share positions 1 and 3 but read different texcoords there.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n\
               f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n";
    let scene = obj::load(&write(dir.path(), obj, None, false)).unwrap();
    let m = &scene.meshes[0];
    assert_eq!(m.positions.len(), 5, "corner 1 splits, corner 3 is shared");
    assert_eq!(m.indices, vec![0, 1, 2, 3, 2, 4]);
    // No normals in the file: computed, facing +Z for this counter-clockwise quad.
    assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    assert_eq!(scene.materials.len(), 1, "default material");
    assert_eq!(m.material, 0);
}

#[test]
fn map_d_becomes_alpha_mask() {
    let dir = tempfile::tempdir().unwrap();
    let mtl = "newmtl leaf\nKd 0.2 0.9 0.2\nmap_Kd checker.png\nmap_d mask.png\n";
    let path = write(
        dir.path(),
        "mtllib mats/room.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl leaf\nf 1 2 3\n",
        Some(mtl),
        true,
    );
    image::GrayImage::from_pixel(2, 3, image::Luma([77])).save(dir.path().join("mats/mask.png")).unwrap();
    let scene = obj::load(&path).unwrap();
    let m = &scene.materials[0];
    assert_eq!(m.alpha_mode, AlphaMode::Mask(0.5));
    let t = &scene.textures[m.base_color_texture.unwrap().texture];
    assert_eq!(&t.rgba8[4..8], &[100, 0, 7, 77]);
}

#[test]
fn obj_index_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", None, false);
    assert!(err(&path).contains("line 4: face vertex index 9 is out of range (3 defined)"));
}

#[test]
fn obj_nan_position() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", None, false);
    let text = err(&path);
    assert!(text.contains("line 2: \"v\" has a non-finite value \"nan\""), "{text}");
}

#[test]
fn obj_numbers_that_overflow_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    for (obj, want) in [
        ("v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "line 2: \"v\" has a non-finite value \"1e39\""),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 0\nf 1//1 2//1 3//1\n",
            "line 4: \"vn\" has a non-finite value \"inf\"",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 -1e40\nf 1/1 2/1 3/1\n",
            "line 4: \"vt\" has a non-finite value \"-1e40\"",
        ),
    ] {
        let text = err(&write(dir.path(), obj, None, false));
        assert!(text.contains(want) && text.contains("(expected a finite number)"), "{obj}: {text}");
    }
}

#[test]
fn mtl_numbers_out_of_range_name_the_library_line_and_range() {
    let dir = tempfile::tempdir().unwrap();
    for (line, want) in [
        ("Kd 0.5 2 0", "line 2: \"Kd\" value \"2\" is not in [0, 1]"),
        ("Kd 0.5 1e39 0", "line 2: \"Kd\" value \"1e39\" is not in [0, 1]"),
        ("Ks 0 -1 0", "line 2: \"Ks\" value \"-1\" is not a finite number ≥ 0"),
        ("Ke 0 nan 0", "line 2: \"Ke\" value \"nan\" is not a finite number ≥ 0"),
        ("d 1.5", "line 2: \"d\" value \"1.5\" is not in [0, 1]"),
        ("Tr -0.25", "line 2: \"Tr\" value \"-0.25\" is not in [0, 1]"),
        ("Ns inf", "line 2: \"Ns\" value \"inf\" is not a finite number ≥ 0"),
        ("Ni 1e39", "line 2: \"Ni\" value \"1e39\" is not a finite number"),
    ] {
        let mtl = format!("newmtl checker\n{line}\nnewmtl glass\n");
        let text = err(&write(dir.path(), OBJ, Some(&mtl), true));
        assert!(
            text.contains("material library \"mats/room.mtl\": ") && text.contains(want),
            "{line}: {text}"
        );
    }
    // In range: loads.
    let mtl = "newmtl checker\nKd 1 0 0.5\nKs 4 4 4\nKe 0 20 0\nd 0\nTr 1\nNs 250\nnewmtl glass\n";
    obj::load(&write(dir.path(), OBJ, Some(mtl), true)).unwrap();
}

#[test]
fn obj_missing_mtl() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), OBJ, None, true);
    let text = err(&path);
    assert!(text.contains("material library: cannot read \"mats/room.mtl\": No such file"), "{text}");
}

#[test]
fn obj_missing_texture() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), OBJ, Some(MTL), false);
    let text = err(&path);
    assert!(
        text.contains("material \"checker\" map_Kd: cannot read \"checker.png\": No such file"),
        "{text}"
    );
}

#[test]
fn obj_zero_area_triangle_is_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n", None, false);
    let scene = obj::load(&path).unwrap();
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(scene.degenerate_triangles, 1);
}

#[test]
fn obj_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    assert!(err(&dir.path().join("room.obj")).contains("cannot read file"));
}
