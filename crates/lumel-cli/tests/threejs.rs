//! lumel's .glb in three.js looks like `lumel render` of it. The Cornell box, a room whose floor
//! has a checker base texture and which a point light lights, and the arcade from Blender (its
//! own nodes and instances, a sun and two point lights) are baked, then drawn by
//! three.js as a user loads them (tools/threejs_render.js, headless Chromium, WebGL on
//! SwiftShader): three's own GLTFLoader and MeshStandardMaterial, the file's own lights, only the
//! MOZ_lightmap plugin lumel ships (examples/threejs/MOZLightmapExtension.js); Khronos PBR
//! Neutral at the same exposure, sRGB out; and by `lumel render` with the same camera. The baked
//! light must not be left active in the file (the room's would light it twice). Controls: the
//! lightmap read through TEXCOORD_0, and no lightmap, must be far off. Skipped, saying why,
//! without node, the npm packages three and playwright-core (through NODE_PATH, as .ci/run
//! installs them) or Chromium.

mod common;

use common::web::{arcade, Client};

const THREE: Client =
    Client { name: "three.js", harness: "threejs_render.js", packages: &["three", "playwright-core"] };
/// The image size both renderers use.
const SIZE: &str = "320x240";
const QUICK: [&str; 6] = ["--samples", "1", "--indirect-samples", "2", "--bounces", "1"];

#[test]
fn three_js_draws_the_lightmaps_as_lumel_does() {
    let settings = [&["--texel-size", "0.02"][..], &QUICK].concat();
    THREE.draws("Cornell box", "builtin:cornell", &settings, SIZE, "0.0025");
}

#[test]
fn three_js_draws_a_textured_floor_as_lumel_does() {
    let dir = tempfile::tempdir().unwrap();
    let gltf = room::write(dir.path());
    let settings = [&["--texel-size", "0.05"][..], &QUICK].concat();
    THREE.draws("textured room", gltf.to_str().unwrap(), &settings, SIZE, room::EXPOSURE);
}

#[test]
fn three_js_draws_the_arcade_from_blender_as_lumel_does() {
    // Nodes under a turned parent, six instances of one mesh, a sun and two point lights: the
    // file's own scene, its lights baked and so not left active.
    let settings = [&["--texels-per-metre", "10"][..], &QUICK].concat();
    THREE.draws("arcade", &arcade(), &settings, SIZE, "0.0004");
}

/// A corner of a room lit by a point light: a floor with a checker base texture (sRGB PNG,
/// tiled twice, mipmapped) and two plain walls, and a camera.
mod room {
    use serde_json::json;
    use std::path::{Path, PathBuf};

    pub const EXPOSURE: &str = "0.5";

    pub fn write(dir: &Path) -> PathBuf {
        let quads: [([f32; 3], [f32; 3], [f32; 3]); 3] = [
            ([-2.0, 0.0, 2.0], [4.0, 0.0, 0.0], [0.0, 0.0, -4.0]), // floor, up
            ([-2.0, 0.0, -2.0], [4.0, 0.0, 0.0], [0.0, 3.0, 0.0]), // back wall, +z
            ([-2.0, 0.0, 2.0], [0.0, 0.0, -4.0], [0.0, 3.0, 0.0]), // left wall, +x
        ];
        let mut bin: Vec<u8> = Vec::new();
        let mut views = Vec::new();
        let mut accessors = Vec::new();
        let mut push = |bytes: Vec<u8>,
                        count: usize,
                        ty: &str,
                        component: u32,
                        minmax: Option<([f32; 3], [f32; 3])>| {
            views.push(json!({ "buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len() }));
            bin.extend(bytes);
            let mut a = json!({ "bufferView": views.len() - 1, "componentType": component, "count": count, "type": ty });
            if let Some((lo, hi)) = minmax {
                a["min"] = json!(lo);
                a["max"] = json!(hi);
            }
            accessors.push(a);
            accessors.len() - 1
        };
        let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        let mut meshes = Vec::new();
        for (i, (o, u, v)) in quads.iter().enumerate() {
            let corner = |a: f32, b: f32| [0, 1, 2].map(|c| o[c] + a * u[c] + b * v[c]);
            let p = [corner(0.0, 0.0), corner(1.0, 0.0), corner(1.0, 1.0), corner(0.0, 1.0)];
            let n = {
                let c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
                let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                c.map(|x| x / l)
            };
            let lo = [0, 1, 2].map(|c| p.iter().map(|q| q[c]).fold(f32::INFINITY, f32::min));
            let hi = [0, 1, 2].map(|c| p.iter().map(|q| q[c]).fold(f32::NEG_INFINITY, f32::max));
            let pos = push(f32s(p.as_flattened()), 4, "VEC3", 5126, Some((lo, hi)));
            let nor = push(f32s(&[n; 4].concat()), 4, "VEC3", 5126, None);
            let uv = push(f32s(&[0.0, 2.0, 2.0, 2.0, 2.0, 0.0, 0.0, 0.0]), 4, "VEC2", 5126, None);
            let ix = push(
                [0u16, 1, 2, 0, 2, 3].iter().flat_map(|x| x.to_le_bytes()).collect(),
                6,
                "SCALAR",
                5123,
                None,
            );
            let attributes = json!({ "POSITION": pos, "NORMAL": nor, "TEXCOORD_0": uv });
            let material = if i == 0 { 0 } else { 1 };
            meshes.push(
                json!({ "primitives": [{ "attributes": attributes, "indices": ix, "material": material }] }),
            );
        }
        std::fs::write(dir.join("room.bin"), &bin).unwrap();
        let checker = image::RgbImage::from_fn(64, 64, |x, y| {
            if (x / 8 + y / 8) % 2 == 0 {
                image::Rgb([200, 80, 40])
            } else {
                image::Rgb([40, 120, 200])
            }
        });
        checker.save(dir.join("checker.png")).unwrap();
        let doc = json!({
            "asset": { "version": "2.0" },
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": { "KHR_lights_punctual": { "lights": [{ "type": "point", "intensity": 20.0 }] } },
            "scene": 0,
            "scenes": [{ "nodes": [0, 1, 2, 3, 4] }],
            "nodes": [
                { "mesh": 0 }, { "mesh": 1 }, { "mesh": 2 },
                { "translation": [0.5, 2.2, 0.5], "extensions": { "KHR_lights_punctual": { "light": 0 } } },
                // At (0, 2, 5), turned down 20° towards the corner.
                { "camera": 0, "translation": [0.0, 2.0, 5.0], "rotation": [-0.17364818, 0.0, 0.0, 0.98480775] },
            ],
            "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.9, "znear": 0.1, "zfar": 100.0 } }],
            "meshes": meshes,
            "materials": [
                { "name": "checker", "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 }, "metallicFactor": 0.0 } },
                { "name": "plaster", "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.75, 0.7, 1.0], "metallicFactor": 0.0 } },
            ],
            "textures": [{ "source": 0 }],
            "images": [{ "uri": "checker.png" }],
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [{ "uri": "room.bin", "byteLength": bin.len() }],
        });
        let path = dir.join("room.gltf");
        std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
        path
    }
}
