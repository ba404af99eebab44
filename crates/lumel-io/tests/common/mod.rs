//! Small glTF files written by the tests themselves (no binary fixtures in the tree).
#![allow(dead_code)]

use base64::Engine;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// A glTF document and its single binary buffer, before it is written out.
pub struct Doc {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Doc {
    pub fn new() -> Self {
        Doc {
            json: json!({ "asset": { "version": "2.0" }, "scene": 0, "scenes": [{ "nodes": [] }],
                          "nodes": [], "meshes": [], "accessors": [], "bufferViews": [] }),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let list = self.json[key].as_array_mut().expect("array");
        list.push(v);
        list.len() - 1
    }

    /// Appends bytes as a buffer view (4-byte aligned) and returns its index.
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        let v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        self.bin.extend_from_slice(bytes);
        self.push("bufferViews", v)
    }

    pub fn floats(&mut self, data: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push(
            "accessors",
            json!({ "bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC3" }),
        )
    }

    /// A POSITION accessor, with the min/max glTF requires (non-finite values skipped).
    pub fn positions(&mut self, data: &[[f32; 3]]) -> usize {
        let a = self.floats(data);
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in data {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        self.json["accessors"][a]["min"] = json!(lo);
        self.json["accessors"][a]["max"] = json!(hi);
        a
    }

    pub fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push(
            "accessors",
            json!({ "bufferView": view, "componentType": 5125, "count": data.len(), "type": "SCALAR" }),
        )
    }

    /// A mesh of one triangle primitive; returns the mesh index.
    pub fn mesh(
        &mut self,
        name: &str,
        positions: &[[f32; 3]],
        normals: Option<&[[f32; 3]]>,
        indices: &[u32],
    ) -> usize {
        let p = self.positions(positions);
        let mut attributes = json!({ "POSITION": p });
        if let Some(n) = normals {
            attributes["NORMAL"] = json!(self.floats(n));
        }
        let ix = self.indices(indices);
        self.push(
            "meshes",
            json!({ "name": name, "primitives": [{ "attributes": attributes, "indices": ix }] }),
        )
    }

    /// Adds a node; `root` puts it in the scene's node list.
    pub fn node(&mut self, node: Value, root: bool) -> usize {
        let i = self.push("nodes", node);
        if root {
            self.json["scenes"][0]["nodes"].as_array_mut().unwrap().push(json!(i));
        }
        i
    }

    fn with_buffer(&self, uri: Option<String>) -> Value {
        let mut json = self.json.clone();
        let mut buffer = json!({ "byteLength": self.bin.len() });
        if let Some(uri) = uri {
            buffer["uri"] = json!(uri);
        }
        json["buffers"] = json!([buffer]);
        json
    }

    /// `<name>.gltf` with the buffer in `<name>.bin` beside it.
    pub fn write_external(&self, dir: &Path, name: &str) -> PathBuf {
        std::fs::write(dir.join(format!("{name}.bin")), &self.bin).unwrap();
        let path = dir.join(format!("{name}.gltf"));
        let json = self.with_buffer(Some(format!("{name}.bin")));
        std::fs::write(&path, serde_json::to_vec_pretty(&json).unwrap()).unwrap();
        path
    }

    /// `<name>.gltf` with the buffer as a base64 data URI.
    pub fn write_data_uri(&self, dir: &Path, name: &str) -> PathBuf {
        let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bin);
        let json = self.with_buffer(Some(format!("data:application/octet-stream;base64,{b64}")));
        let path = dir.join(format!("{name}.gltf"));
        std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
        path
    }

    /// `<name>.glb` with the buffer in the BIN chunk.
    pub fn write_glb(&self, dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, glb_bytes(&self.with_buffer(None), &self.bin)).unwrap();
        path
    }
}

pub fn glb_bytes(json: &Value, bin: &[u8]) -> Vec<u8> {
    lumel_io::gltf::export::assemble_glb(serde_json::to_vec(json).unwrap(), bin)
}

/// A document with one root node holding mesh "wall": a unit quad (two triangles) in z = 0.
pub fn wall() -> Doc {
    let mut d = Doc::new();
    let quad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let m = d.mesh("wall", &quad, Some(&[[0.0, 0.0, 1.0]; 4]), &[0, 1, 2, 0, 2, 3]);
    d.node(json!({ "name": "wall", "mesh": m }), true);
    d
}

/// The error text of a failed load, which must name the file.
pub fn err_text(r: lumel_io::Result<lumel_scene::Scene>, file: &str) -> String {
    match r {
        Ok(_) => panic!("loading {file} should fail"),
        Err(e) => {
            let text = e.to_string();
            assert!(text.contains(file), "error does not name {file}: {text}");
            text
        }
    }
}

/// 61 × 45 texels (partial BC6H blocks on two edges): a sunlit wall (≈ 30 klx, tinted), a
/// soft shadow edge down to a shaded part (≈ 300 lx), a dark corner (≈ 3 lx) and a strip of
/// unused black texels, as a chart atlas page holds.
pub fn baked_like_page() -> lumel_scene::Lightmap {
    let (w, h) = (61u32, 45u32);
    let mut lm = lumel_scene::Lightmap::new(w, h, lumel_scene::LightmapFilter::Bilinear);
    for y in 0..h {
        for x in 0..w {
            let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
            let sun = 1.0 / (1.0 + (-(u - 0.5) * 40.0).exp()); // soft shadow edge across u
            let shade = 300.0 * (1.0 + 0.5 * (6.0 * v).sin());
            let corner = if u < 0.2 && v > 0.7 { 0.01 } else { 1.0 };
            let e = (shade + 30000.0 * sun * (0.8 + 0.2 * (3.0 * v).cos())) * corner;
            let t = [e * (1.0 + 0.1 * u), e * 0.95, e * (0.8 + 0.15 * v)];
            lm.texels[(y * w + x) as usize] = if x >= 57 { [0.0; 3] } else { t };
        }
    }
    lm
}

/// The names in folder `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// A scene of one triangle named `name`: the least the exporter accepts.
pub fn triangle_scene(name: &str) -> lumel_scene::Scene {
    use glam::{Vec2, Vec3};
    lumel_scene::Scene {
        name: name.into(),
        meshes: vec![lumel_scene::Mesh {
            name: "floor".into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            normals: vec![Vec3::Y; 3],
            uv0: vec![Vec2::ZERO; 3],
            indices: vec![0, 2, 1],
            ..Default::default()
        }],
        materials: vec![lumel_scene::Material::default()],
        ..Default::default()
    }
}

#[path = "../../../lumel-cli/tests/common/skip.rs"]
mod skip;
#[allow(unused_imports)]
pub use skip::skip;
