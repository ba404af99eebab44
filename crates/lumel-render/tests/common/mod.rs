//! Synthetic scenes for the render tests: quads facing a camera that they exactly fill.
#![allow(dead_code)]

use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{Camera, Lightmap, LightmapFilter, LightmapRef, Material, Mesh, Scene, Texture};

/// Even and ≡ 2 (mod 4): pixel centres then land on texel centres of 2-texel-wide maps.
pub const SIZE: u32 = 66;

/// A camera at +Z whose 60° frustum exactly frames the square [-1,1]² at z = 0.
pub fn framing_camera() -> Camera {
    let yfov = 60f32.to_radians();
    let d = 1.0 / (yfov * 0.5).tan();
    let mut cam = Camera::look_at("test", Vec3::new(0.0, 0.0, d), Vec3::ZERO, yfov);
    cam.znear = 0.1;
    cam.zfar = 10.0;
    cam
}

/// A CCW quad (seen from +Z) over [x0,x1]×[y0,y1] at depth z; uv0 = uv1 with (0,0) top-left.
pub fn quad(name: &str, material: usize, x0: f32, x1: f32, y0: f32, y1: f32, z: f32) -> Mesh {
    let uv = vec![Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0)];
    Mesh {
        name: name.into(),
        material,
        positions: vec![
            Vec3::new(x0, y0, z),
            Vec3::new(x1, y0, z),
            Vec3::new(x1, y1, z),
            Vec3::new(x0, y1, z),
        ],
        normals: vec![Vec3::Z; 4],
        uv0: uv.clone(),
        uv1: Some(uv),
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    }
}

pub fn full_quad() -> Mesh {
    quad("quad", 0, -1.0, 1.0, -1.0, 1.0, 0.0)
}

pub fn lightmap(width: u32, height: u32, texels: Vec<[f32; 3]>, filter: LightmapFilter) -> Lightmap {
    Lightmap { width, height, texels, filter, ao: None, direction: None, encoded: None, shadowmask: None }
}

pub fn lit_material(page: usize) -> Material {
    Material {
        name: format!("lit {page}"),
        lightmap: Some(LightmapRef { page, intensity: 1.0 }),
        ..Default::default()
    }
}

/// One full-frame quad, white, under a constant lightmap of `e` lux.
pub fn constant_scene(e: f32) -> Scene {
    Scene {
        name: "constant".into(),
        meshes: vec![full_quad()],
        materials: vec![lit_material(0)],
        lightmaps: vec![lightmap(4, 4, vec![[e; 3]; 16], LightmapFilter::Nearest)],
        ..Default::default()
    }
}

pub fn checker_texture(a: [u8; 4], b: [u8; 4]) -> Texture {
    Texture { name: "checker".into(), width: 2, height: 2, srgb: true, rgba8: [a, b, b, a].concat() }
}

pub fn rgb(img: &image::RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(x, y);
    [p[0], p[1], p[2]]
}

pub fn assert_near(got: [u8; 3], want: [u8; 3], what: &str) {
    let ok = got.iter().zip(want).all(|(g, w)| g.abs_diff(w) <= 1);
    assert!(ok, "{what}: got {got:?}, expected {want:?} (±1)");
}

pub fn base_factor(r: f32, g: f32, b: f32, a: f32) -> Vec4 {
    Vec4::new(r, g, b, a)
}
