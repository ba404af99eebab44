//! Random glTF scenes, built from `arbitrary` bytes: meshes, materials, nodes (instances,
//! hierarchies, TRS or matrices), KHR lights, a camera and lumel's extras. Most numbers lie
//! within the spec's ranges; now and then one does not (a negative or overflowing intensity,
//! a colour above 1, a NaN vertex, a zero scale, an index past the end, a node cycle), and the
//! scene says so. Shared by the property test (`tests/scene_property.rs`) and the `gltf_bake`
//! fuzz target.

use arbitrary::{Result, Unstructured};
use serde_json::{json, Map, Value};
use std::f64::consts::{FRAC_PI_2, PI};

/// A generated scene: a `.glb`, and whether anything in it lies outside glTF's ranges.
pub struct Generated {
    /// The binary glTF.
    pub glb: Vec<u8>,
    /// What was drawn outside the spec's ranges (empty: a legal file).
    pub hostile: Vec<String>,
}

/// Numbers a careless exporter or a crafted file may hold where a legal one belongs.
const ODD: [f64; 9] = [-5.0, 1e39, -1e39, 0.0, 1e-40, 1e30, 2.5, -0.0, 1e6];

/// The spec's ranges: [0, 1], [0, ∞), (0, ∞), any finite number.
const UNIT: (f64, f64) = (0.0, 1.0);
const NON_NEGATIVE: (f64, f64) = (0.0, f64::MAX);
const POSITIVE: (f64, f64) = (f64::MIN_POSITIVE, f64::MAX);
const FINITE: (f64, f64) = (f64::MIN, f64::MAX);

struct Gen<'a, 'b> {
    u: &'a mut Unstructured<'b>,
    json: Map<String, Value>,
    bin: Vec<u8>,
    hostile: Vec<String>,
    /// One draw in `odds` goes outside the ranges (0: never).
    odds: u32,
}

/// Builds a scene from `u`; `odds` is how rarely a value goes outside its range (one draw in
/// `odds`; 0 keeps every value legal).
pub fn scene(u: &mut Unstructured, odds: u32) -> Result<Generated> {
    let mut g = Gen { u, json: Map::new(), bin: Vec::new(), hostile: Vec::new(), odds };
    g.json.insert("asset".into(), json!({"version": "2.0", "generator": "lumel scene generator"}));
    let materials = g.u.int_in_range(1..=3)?;
    let m: Vec<Value> = (0..materials).map(|_| g.material()).collect::<Result<_>>()?;
    g.json.insert("materials".into(), Value::Array(m));
    let meshes = g.u.int_in_range(1..=3)?;
    let m: Vec<Value> = (0..meshes).map(|_| g.mesh(materials)).collect::<Result<_>>()?;
    g.json.insert("meshes".into(), Value::Array(m));
    let lights = g.u.int_in_range(0..=3)?;
    let l: Vec<Value> = (0..lights).map(|_| g.light()).collect::<Result<_>>()?;
    if lights > 0 {
        g.json.insert("extensions".into(), json!({"KHR_lights_punctual": {"lights": l}}));
        g.json.insert("extensionsUsed".into(), json!(["KHR_lights_punctual"]));
    }
    g.nodes(meshes, lights)?;
    g.buffer();
    Ok(Generated { glb: glb(&Value::Object(g.json), &g.bin), hostile: g.hostile })
}

impl Gen<'_, '_> {
    /// Whether this draw goes outside the ranges, noting `what` if it does.
    fn odd(&mut self, what: &str) -> Result<bool> {
        if self.odds == 0 || self.u.int_in_range(0..=self.odds - 1)? != 0 {
            return Ok(false);
        }
        self.hostile.push(what.to_string());
        Ok(true)
    }

    /// A number in `lo..=hi`, or now and then one of [`ODD`], noted as `what` when it lies
    /// outside `legal`, the range the spec allows (a finite f32 besides).
    fn num(&mut self, what: &str, (lo, hi): (f64, f64), legal: (f64, f64)) -> Result<f64> {
        if self.odd(what)? {
            let v = *self.u.choose(&ODD)?;
            if (legal.0..=legal.1).contains(&v) && (v as f32).is_finite() {
                self.hostile.pop();
            }
            return Ok(v);
        }
        let t = f64::from(self.u.int_in_range(0..=1000u32)?) / 1000.0;
        Ok(lo + (hi - lo) * t)
    }

    fn colour(&mut self, what: &str, n: usize) -> Result<Vec<f64>> {
        (0..n).map(|_| self.num(what, (0.0, 1.0), UNIT)).collect()
    }

    fn material(&mut self) -> Result<Value> {
        let mut pbr = Map::new();
        let mut base = self.colour("baseColorFactor", 3)?;
        base.push(self.num("baseColorFactor alpha", (0.0, 1.0), UNIT)?);
        pbr.insert("baseColorFactor".into(), json!(base));
        pbr.insert("metallicFactor".into(), json!(self.num("metallicFactor", (0.0, 1.0), UNIT)?));
        pbr.insert("roughnessFactor".into(), json!(self.num("roughnessFactor", (0.0, 1.0), UNIT)?));
        let mut m = Map::new();
        m.insert("pbrMetallicRoughness".into(), Value::Object(pbr));
        if self.u.ratio(1, 3)? {
            m.insert("emissiveFactor".into(), json!(self.colour("emissiveFactor", 3)?));
            if self.u.arbitrary()? {
                let s = self.num("emissiveStrength", (0.0, 50.0), NON_NEGATIVE)?;
                m.insert(
                    "extensions".into(),
                    json!({"KHR_materials_emissive_strength": {"emissiveStrength": s}}),
                );
            }
        }
        match self.u.int_in_range(0..=3)? {
            0 => {
                m.insert("alphaMode".into(), json!("MASK"));
                m.insert("alphaCutoff".into(), json!(self.num("alphaCutoff", (0.0, 1.0), NON_NEGATIVE)?));
            }
            1 => {
                m.insert("alphaMode".into(), json!("BLEND"));
            }
            _ => {}
        }
        m.insert("doubleSided".into(), json!(self.u.arbitrary::<bool>()?));
        if self.u.ratio(1, 4)? {
            let t = self.num("lumel_texel_size", (0.1, 0.5), (1e-5, 1000.0))?;
            m.insert("extras".into(), json!({"lumel_texel_size": t}));
        }
        Ok(Value::Object(m))
    }

    /// Triangles as corner positions: a quad, a box or a soup of random triangles.
    fn triangles(&mut self) -> Result<Vec<[f32; 3]>> {
        let size = self.num("mesh size", (0.1, 4.0), FINITE)? as f32;
        let corners = match self.u.int_in_range(0..=2)? {
            0 => {
                let (a, b) = ([0.0, 0.0, 0.0], [size, 0.0, 0.0]);
                let (c, d) = ([size, 0.0, -size], [0.0, 0.0, -size]);
                vec![a, b, c, a, c, d]
            }
            1 => cube(size),
            _ => {
                let n = self.u.int_in_range(1..=8)?;
                let mut v = Vec::with_capacity(3 * n);
                for _ in 0..3 * n {
                    let p =
                        [0; 3].map(|_| f32::from(self.u.int_in_range(-100i16..=100).unwrap_or(0)) / 100.0);
                    v.push(p.map(|x| x * size));
                }
                v
            }
        };
        Ok(corners)
    }

    fn mesh(&mut self, materials: usize) -> Result<Value> {
        let mut corners = self.triangles()?;
        if self.odd("non-finite vertex")? {
            let k = self.u.choose_index(corners.len())?;
            corners[k][self.u.choose_index(3)?] = *self.u.choose(&[f32::NAN, f32::INFINITY, 3e38])?;
        }
        let normals: Vec<[f32; 3]> = corners
            .chunks(3)
            .flat_map(|t| {
                let n = face_normal(t);
                [n, n, n]
            })
            .collect();
        let uvs: Vec<[f32; 2]> = corners.iter().map(|p| [p[0] * 0.25, p[2] * 0.25]).collect();
        let count = corners.len() as u32;
        let mut indices: Vec<u32> = (0..count).collect();
        if self.odd("index past the end")? {
            indices[0] = count + 5;
        }
        let position = self.accessor(&flat(&corners), "VEC3", true);
        let normal = self.accessor(&flat(&normals), "VEC3", false);
        let uv = self.accessor(&flat(&uvs), "VEC2", false);
        let index = self.index_accessor(&indices);
        let material = if self.odd("material past the end")? {
            materials + 2
        } else {
            self.u.choose_index(materials)?
        };
        let mut attributes = json!({"POSITION": position, "NORMAL": normal});
        if self.u.ratio(3, 4)? {
            attributes["TEXCOORD_0"] = json!(uv);
        }
        Ok(json!({"primitives": [{"attributes": attributes, "indices": index, "material": material}]}))
    }

    fn light(&mut self) -> Result<Value> {
        let kind = *self.u.choose(&["point", "spot", "directional"])?;
        let mut l = Map::new();
        l.insert("type".into(), json!(kind));
        l.insert("color".into(), json!(self.colour("light color", 3)?));
        l.insert("intensity".into(), json!(self.num("light intensity", (0.0, 2000.0), NON_NEGATIVE)?));
        if kind != "directional" && self.u.arbitrary()? {
            l.insert("range".into(), json!(self.num("light range", (0.5, 50.0), POSITIVE)?));
        }
        if kind == "spot" {
            let outer = self.num("outerConeAngle", (0.1, FRAC_PI_2), (1e-6, FRAC_PI_2))?;
            let inner = self.num("innerConeAngle", (0.0, 0.99), (0.0, 0.99))? * outer;
            l.insert("spot".into(), json!({"innerConeAngle": inner, "outerConeAngle": outer}));
        }
        if self.u.ratio(1, 4)? {
            l.insert("extras".into(), json!({"lumel_runtime": true}));
        }
        Ok(Value::Object(l))
    }

    /// A node's placement: TRS (any part may be absent) or, now and then, a matrix.
    fn placement(&mut self, node: &mut Map<String, Value>) -> Result<()> {
        if self.u.ratio(1, 6)? {
            let s = self.num("matrix scale", (0.2, 2.0), FINITE)?;
            let t = [0; 3].map(|_| self.num("matrix translation", (-3.0, 3.0), FINITE).unwrap_or(0.0));
            let m = [s, 0.0, 0.0, 0.0, 0.0, s, 0.0, 0.0, 0.0, 0.0, s, 0.0, t[0], t[1], t[2], 1.0];
            node.insert("matrix".into(), json!(m));
            return Ok(());
        }
        if self.u.arbitrary()? {
            let t = [0; 3].map(|_| self.num("translation", (-3.0, 3.0), FINITE).unwrap_or(0.0));
            node.insert("translation".into(), json!(t));
        }
        if self.u.arbitrary()? {
            let (axis, angle) = (self.u.choose_index(3)?, self.num("rotation angle", (-PI, PI), FINITE)?);
            let mut q = [0.0, 0.0, 0.0, (angle / 2.0).cos()];
            q[axis] = (angle / 2.0).sin();
            if self.odd("unnormalised rotation")? {
                q = [0.0, 0.0, 0.0, 0.0];
            }
            node.insert("rotation".into(), json!(q));
        }
        if self.u.arbitrary()? {
            let s = [0; 3].map(|_| self.num("scale", (0.25, 2.0), FINITE).unwrap_or(1.0));
            node.insert("scale".into(), json!(s));
        }
        Ok(())
    }

    /// Nodes: each mesh at least once (some twice, as instances), the lights, now and then a
    /// probe volume; some under a parent.
    fn nodes(&mut self, meshes: usize, lights: usize) -> Result<()> {
        let mut nodes: Vec<Map<String, Value>> = Vec::new();
        for k in 0..meshes + self.u.int_in_range(0..=2)? {
            let mut n = Map::new();
            n.insert("name".into(), json!(format!("object{k}")));
            n.insert("mesh".into(), json!(k % meshes));
            self.placement(&mut n)?;
            if self.u.ratio(1, 6)? {
                n.insert("extras".into(), json!({"lumel_probe_lit": true}));
            }
            nodes.push(n);
        }
        for k in 0..lights {
            let mut n = Map::new();
            n.insert("name".into(), json!(format!("light{k}")));
            let p = [0; 3].map(|_| self.num("light position", (-3.0, 3.0), FINITE).unwrap_or(1.0));
            n.insert("translation".into(), json!([p[0], p[1].abs() + 1.0, p[2]]));
            n.insert("rotation".into(), json!([-0.5, 0.0, 0.0, 0.866_025_4]));
            n.insert("extensions".into(), json!({"KHR_lights_punctual": {"light": k}}));
            nodes.push(n);
        }
        if self.u.ratio(1, 3)? {
            let yfov = self.num("yfov", (0.3, 1.5), (1e-6, PI - 1e-6))?;
            let znear = self.num("znear", (0.01, 0.5), POSITIVE)?;
            let zfar = self.num("zfar", (10.0, 100.0), POSITIVE)?;
            let camera =
                json!({"type": "perspective", "perspective": {"yfov": yfov, "znear": znear, "zfar": zfar}});
            let at = push(&mut self.json, "cameras", camera);
            let mut n = Map::new();
            n.insert("name".into(), json!("camera"));
            n.insert("translation".into(), json!([0.0, 1.0, 5.0]));
            n.insert("camera".into(), json!(at));
            nodes.push(n);
        }
        if self.u.ratio(1, 5)? {
            let spacing = self.num("probe spacing", (0.25, 2.0), POSITIVE)?;
            let mut n = Map::new();
            n.insert("name".into(), json!("probes"));
            n.insert("scale".into(), json!([3.0, 2.0, 3.0]));
            n.insert("extras".into(), json!({"lumel_probe_volume": {"spacing": spacing}}));
            nodes.push(n);
        }
        let mut roots = Vec::new();
        for k in 0..nodes.len() {
            // A node goes under an earlier one, or is a root: no cycles unless drawn.
            if k > 0 && self.u.ratio(1, 4)? {
                let parent = self.u.choose_index(k)?;
                push_child(&mut nodes[parent], k);
            } else {
                roots.push(k);
            }
        }
        if nodes.len() > 1 && self.odd("node cycle")? {
            push_child(&mut nodes[1], 0);
            push_child(&mut nodes[0], 1);
        }
        self.json.insert("nodes".into(), json!(nodes));
        self.json.insert("scenes".into(), json!([{"nodes": roots}]));
        self.json.insert("scene".into(), json!(0));
        Ok(())
    }

    /// Appends `data` as a float accessor (with min and max when `bounds` and they are
    /// finite) and returns its index.
    fn accessor(&mut self, data: &[f32], kind: &str, bounds: bool) -> usize {
        let width = if kind == "VEC3" { 3 } else { 2 };
        let view = self.view(bytemuck_f32(data), Some(34962));
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": data.len() / width, "type": kind});
        if bounds && data.iter().all(|x| x.is_finite()) {
            let axis = |k: usize| data.iter().skip(k).step_by(width);
            let min: Vec<f32> = (0..width).map(|k| axis(k).copied().fold(f32::INFINITY, f32::min)).collect();
            let max: Vec<f32> =
                (0..width).map(|k| axis(k).copied().fold(f32::NEG_INFINITY, f32::max)).collect();
            a["min"] = json!(min);
            a["max"] = json!(max);
        }
        push(&mut self.json, "accessors", a)
    }

    fn index_accessor(&mut self, indices: &[u32]) -> usize {
        let bytes: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(bytes, Some(34963));
        let a = json!({"bufferView": view, "componentType": 5125, "count": indices.len(), "type": "SCALAR"});
        push(&mut self.json, "accessors", a)
    }

    fn view(&mut self, bytes: Vec<u8>, target: Option<u32>) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(&bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        push(&mut self.json, "bufferViews", v)
    }

    fn buffer(&mut self) {
        self.json.insert("buffers".into(), json!([{"byteLength": self.bin.len()}]));
    }
}

fn push(json: &mut Map<String, Value>, key: &str, v: Value) -> usize {
    let a = json.entry(key).or_insert_with(|| json!([])).as_array_mut().expect("an array");
    a.push(v);
    a.len() - 1
}

fn push_child(node: &mut Map<String, Value>, child: usize) {
    node.entry("children").or_insert_with(|| json!([])).as_array_mut().expect("an array").push(json!(child));
}

fn flat<const N: usize>(v: &[[f32; N]]) -> Vec<f32> {
    v.iter().flatten().copied().collect()
}

fn bytemuck_f32(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// The unit normal of triangle `t`, or +Y where it has no area (or is not finite).
fn face_normal(t: &[[f32; 3]]) -> [f32; 3] {
    let (a, b, c) = (t[0], t[1], t[2]);
    let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 1e-12 && len.is_finite() {
        n.map(|x| x / len)
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// The 12 triangles of an axis-aligned cube of side `s` on the origin, facing out.
fn cube(s: f32) -> Vec<[f32; 3]> {
    let h = s / 2.0;
    let mut v = Vec::new();
    for axis in 0..3 {
        for sign in [-h, h] {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[w] = b;
                p
            };
            let (p0, p1, p2, p3) = (corner(-h, -h), corner(h, -h), corner(h, h), corner(-h, h));
            if sign > 0.0 {
                v.extend([p0, p1, p2, p0, p2, p3]);
            } else {
                v.extend([p0, p2, p1, p0, p3, p2]);
            }
        }
    }
    v
}

/// A binary glTF of `json` and `bin`.
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    lumel_io::gltf::export::assemble_glb(serde_json::to_vec(json).expect("JSON"), bin)
}
