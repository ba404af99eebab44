//! The user's scene written back: every node of [`Scene::nodes`] with its name, transform,
//! children and extras, its mesh split out of the batches it was baked in.
//!
//! The atlas merges the meshes of a (material, page) into one batch; each batch triangle
//! knows its input mesh and triangle ([`lumel_scene::Provenance`]). A node gets back one
//! primitive per input primitive and batch, in its own space, its vertices those of the
//! batch (split where charts meet) with TEXCOORD_1 into the batch's page. Instances (nodes of
//! one glTF mesh) get a glTF mesh each whose primitives share every accessor but TEXCOORD_1,
//! as the MOZ_lightmap spec suggests; where their triangles were laid out differently (one
//! split across two pages) each instance is written on its own.

use super::document::{extras_of, index, probe_node, Attributes, Builder, Geometry, BAKED_LIGHT};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use gltf::json::{accessor, mesh, scene, Index};
use lumel_scene::{Origin, Scene};
use serde_json::{Map, Value};
use std::collections::{BTreeMap, HashMap};

/// The node extras lumel writes itself from the scene (and so drops from a node's own).
const LUMEL_NODE_EXTRAS: [&str; 3] = [BAKED_LIGHT, "lumel_area_light", "lumel_probe"];

/// Where a triangle of an input mesh went: (batch mesh, batch triangle, input triangle).
type Piece = (usize, usize, u32);

/// Where the triangles of one input mesh went.
type Pieces = Vec<Piece>;

/// One placement of an input primitive: its pieces and its node's world transform.
type Instance<'a> = (&'a [Piece], Mat4);

/// An input mesh: its place in the file, or (built in code) its index among the inputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Key {
    Origin(Origin),
    Input(usize),
}

/// What the scene's lights, cameras and probes sit on: the kept nodes take theirs.
#[derive(Default)]
pub(super) struct Placed {
    /// Per light, true when a kept node carries it.
    pub lights: Vec<bool>,
    /// Per camera.
    pub cameras: Vec<bool>,
    /// Per probe.
    pub probes: Vec<bool>,
}

/// Writes the scene's meshes as the user's nodes (see the module docs): the kept nodes first
/// (node `i` of the file is glTF node `i`), then a root node per input mesh built in code and
/// per mesh with no input. Returns which lights, cameras and probes those nodes carry.
pub(super) fn write(b: &mut Builder, scene: &Scene, baked: bool) -> Placed {
    let (parts, loose) = pieces(scene);
    let mut placed = Placed {
        lights: vec![false; scene.lights.len()],
        cameras: vec![false; scene.cameras.len()],
        probes: vec![false; scene.probes.len()],
    };
    let meshes = node_meshes(b, scene, &parts);
    let first = b.root.nodes.len();
    let mut children: Vec<Vec<Index<scene::Node>>> = vec![Vec::new(); scene.nodes.len()];
    for (i, n) in scene.nodes.iter().enumerate() {
        if let Some(p) = n.parent.filter(|&p| p < i) {
            children[p].push(index(first + i));
        }
    }
    for (i, n) in scene.nodes.iter().enumerate() {
        let mut node = scene::Node {
            name: n.name.clone(),
            mesh: meshes[i],
            children: Some(std::mem::take(&mut children[i])).filter(|c| !c.is_empty()),
            translation: (n.translation != Vec3::ZERO).then(|| n.translation.to_array()),
            rotation: (n.rotation != glam::Quat::IDENTITY)
                .then(|| scene::UnitQuaternion(n.rotation.normalize().to_array())),
            scale: (n.scale != Vec3::ONE).then(|| n.scale.to_array()),
            ..Default::default()
        };
        let mut extras = own_extras(n.extras.as_deref());
        let light = n.light.filter(|&l| l < scene.lights.len());
        let camera = n.camera.filter(|&c| c < scene.cameras.len());
        let probe = n.probe.filter(|&p| p < scene.probes.len());
        let attached = light.map(|l| b.light_node(&scene.lights[l], baked)).into_iter();
        let attached = attached.chain(camera.map(|c| b.camera_node(&scene.cameras[c])));
        for a in attached.chain(probe.map(|p| probe_node(&scene.probes[p]))) {
            node.extensions = node.extensions.or(a.extensions);
            node.camera = node.camera.or(a.camera);
            if let Some(Value::Object(more)) = a.extras.and_then(|e| serde_json::from_str(e.get()).ok()) {
                extras.extend(more);
            }
        }
        light.inspect(|&l| placed.lights[l] = true);
        camera.inspect(|&c| placed.cameras[c] = true);
        probe.inspect(|&p| placed.probes[p] = true);
        node.extras = user_extras(n.extras.as_deref(), extras);
        b.root.push(node);
    }
    for (key, (name, pieces)) in &parts {
        if matches!(key, Key::Input(_)) {
            let primitives = primitives(b, scene, &[(pieces.as_slice(), Mat4::IDENTITY)]);
            let mesh =
                b.push_gltf_mesh(Some(name.clone()), primitives.into_iter().next().unwrap_or_default());
            b.root.push(scene::Node { name: Some(name.clone()), mesh: Some(mesh), ..Default::default() });
        }
    }
    for &m in &loose {
        b.push_mesh(&scene.meshes[m]);
    }
    placed
}

/// Every input mesh's triangles by key, with its name, and the meshes that are no input's.
fn pieces(scene: &Scene) -> (BTreeMap<Key, (String, Pieces)>, Vec<usize>) {
    let mut parts: BTreeMap<Key, (String, Pieces)> = BTreeMap::new();
    let mut loose = Vec::new();
    for (bi, m) in scene.meshes.iter().enumerate() {
        let triangles = m.indices.len() / 3;
        if let Some(p) = &m.provenance {
            for (bt, &[part, source]) in p.triangles.iter().enumerate().take(triangles) {
                let Some(part) = p.parts.get(part as usize) else { continue };
                let key = part.origin.map_or(Key::Input(part.input), Key::Origin);
                let entry = parts.entry(key).or_insert_with(|| (part.name.clone(), Vec::new()));
                entry.1.push((bi, bt, source));
            }
        } else if let Some(o) = m.origin {
            let entry = parts.entry(Key::Origin(o)).or_insert_with(|| (m.name.clone(), Vec::new()));
            entry.1.extend((0..triangles).map(|t| (bi, t, t as u32)));
        } else {
            loose.push(bi);
        }
    }
    // An origin must name a kept node; one that does not is written like a mesh built in code.
    let stray: Vec<Key> = parts
        .keys()
        .filter(|k| matches!(k, Key::Origin(o) if o.node >= scene.nodes.len()))
        .copied()
        .collect();
    for (n, k) in stray.into_iter().enumerate() {
        if let Some(v) = parts.remove(&k) {
            parts.insert(Key::Input(usize::MAX - n), v);
        }
    }
    (parts, loose)
}

/// The glTF mesh of each kept node (instances written together), `None` for a node without
/// triangles.
fn node_meshes(
    b: &mut Builder,
    scene: &Scene,
    parts: &BTreeMap<Key, (String, Pieces)>,
) -> Vec<Option<Index<mesh::Mesh>>> {
    // Per node, its input primitives in order.
    let mut prims: Vec<Vec<&Pieces>> = vec![Vec::new(); scene.nodes.len()];
    for (key, (_, pieces)) in parts {
        if let Key::Origin(o) = key {
            prims[o.node].push(pieces);
        }
    }
    // Instances: the nodes of one glTF mesh; a node of no glTF mesh stands alone.
    let mut groups: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
    for (i, n) in scene.nodes.iter().enumerate().filter(|(i, _)| !prims[*i].is_empty()) {
        groups.entry(n.mesh.map_or((1, i), |m| (0, m))).or_default().push(i);
    }
    let mut out = vec![None; scene.nodes.len()];
    for nodes in groups.values() {
        let worlds: Vec<Mat4> = nodes.iter().map(|&n| scene.node_world(n)).collect();
        let instances: Vec<Vec<Instance>> = (0..prims[nodes[0]].len())
            .map(|j| {
                let of = |k: usize| prims[nodes[k]].get(j).map(|p| (p.as_slice(), worlds[k]));
                (0..nodes.len()).filter_map(of).collect()
            })
            .collect();
        let shared = instances.iter().all(|i| i.len() == nodes.len())
            && nodes.iter().all(|&n| prims[n].len() == prims[nodes[0]].len())
            && instances.iter().all(|i| same_layout(scene, i));
        if shared {
            let per_prim: Vec<Vec<Vec<mesh::Primitive>>> =
                instances.iter().map(|i| primitives(b, scene, i)).collect();
            for (k, &n) in nodes.iter().enumerate() {
                let mine = per_prim.iter().flat_map(|p| p[k].clone()).collect();
                out[n] = Some(b.push_gltf_mesh(mesh_name(scene, n), mine));
            }
        } else {
            for (k, &n) in nodes.iter().enumerate() {
                let mine = prims[n]
                    .iter()
                    .flat_map(|p| primitives(b, scene, &[(p.as_slice(), worlds[k])]).remove(0))
                    .collect();
                out[n] = Some(b.push_gltf_mesh(mesh_name(scene, n), mine));
            }
        }
    }
    out
}

fn mesh_name(scene: &Scene, n: usize) -> Option<String> {
    let node = &scene.nodes[n];
    node.mesh_name.clone().or_else(|| node.name.clone())
}

/// True when every instance's triangles lie in batches of the same materials, in the same
/// input order: then they can share one vertex list.
fn same_layout(scene: &Scene, instances: &[Instance]) -> bool {
    let signature = |pieces: &[Piece]| -> Vec<(usize, u32)> {
        let mut s: Vec<(usize, u32)> =
            pieces.iter().map(|&(b, _, t)| (scene.meshes[b].material, t)).collect();
        s.sort_unstable_by_key(|&(m, t)| (m, t));
        s
    };
    let first = signature(instances[0].0);
    instances.iter().all(|(p, w)| signature(p) == first && w.is_finite() && w.determinant() != 0.0)
}

/// The primitives of one input primitive placed `instances` times (each its pieces and node
/// world transform), per instance one per material: all instances share the vertex
/// attributes and indices of the first and have their own TEXCOORD_1.
fn primitives(b: &mut Builder, scene: &Scene, instances: &[Instance]) -> Vec<Vec<mesh::Primitive>> {
    let mut out = vec![Vec::new(); instances.len()];
    let mut by_material: BTreeMap<usize, Vec<Pieces>> = BTreeMap::new();
    for (k, (pieces, _)) in instances.iter().enumerate() {
        for &(bi, bt, t) in pieces.iter() {
            let lists = by_material
                .entry(scene.meshes[bi].material)
                .or_insert_with(|| vec![Vec::new(); instances.len()]);
            lists[k].push((bi, bt, t));
        }
    }
    for (material, mut lists) in by_material {
        lists.iter_mut().for_each(|l| l.sort_unstable_by_key(|&(_, _, t)| t));
        let worlds: Vec<Mat4> = instances.iter().map(|i| i.1).collect();
        let (shared, uv1) = split(scene, &lists, &worlds);
        let geometry = Geometry {
            positions: &shared.positions,
            normals: &shared.normals,
            uv0: &shared.uv0,
            tangents: shared.tangents.as_deref(),
            colors: shared.colors.as_deref(),
            indices: &shared.indices,
        };
        let (attributes, indices): (Attributes, Index<accessor::Accessor>) = b.push_geometry(&geometry);
        for (k, uv) in uv1.iter().enumerate() {
            out[k].push(b.primitive(attributes.clone(), indices, uv.as_deref(), material));
        }
    }
    out
}

/// One vertex list for all instances (`lists`: per instance its triangles, in the same input
/// order; `worlds`: per instance its node's world transform), in the space of the first's
/// node: corners share a vertex where every instance's batch does. Returns it with each
/// instance's lightmap UVs.
fn split(scene: &Scene, lists: &[Pieces], worlds: &[Mat4]) -> (Shared, Vec<Option<Vec<Vec2>>>) {
    let world = worlds[0];
    let inverse = world.inverse();
    let linear = Mat3::from_mat4(world);
    let mirrored = linear.determinant() < 0.0;
    let to_local_normal = linear.transpose();
    let to_local_vector = Mat3::from_mat4(inverse);
    let first = &lists[0];
    let m0 = |c: usize| &scene.meshes[first[c / 3].0];
    let has = |f: &dyn Fn(&lumel_scene::Mesh) -> bool| first.iter().any(|&(bi, _, _)| f(&scene.meshes[bi]));
    let mut s = Shared {
        tangents: has(&|m| m.tangents.is_some()).then(Vec::new),
        colors: has(&|m| m.colors.is_some()).then(Vec::new),
        ..Default::default()
    };
    let mut uv1: Vec<Option<Vec<Vec2>>> = lists
        .iter()
        .map(|l| l.iter().all(|&(bi, _, _)| scene.meshes[bi].uv1.is_some()).then(Vec::new))
        .collect();
    let mut vertex: HashMap<Vec<u32>, u32> = HashMap::new();
    for c in 0..first.len() * 3 {
        // glTF winding in the node's space: the import flipped it under a mirroring node.
        let corner = |world: &Mat4| if world.determinant() < 0.0 { [0, 2, 1][c % 3] } else { c % 3 };
        let ids: Vec<u32> = (lists.iter().zip(worlds))
            .map(|(l, w)| scene.meshes[l[c / 3].0].indices[3 * l[c / 3].1 + corner(w)])
            .collect();
        let next = vertex.len() as u32;
        let id = *vertex.entry(ids.clone()).or_insert(next);
        if id == next {
            let (m, v) = (m0(c), ids[0] as usize);
            s.positions.push(inverse.transform_point3(m.positions[v]));
            s.normals.push((to_local_normal * m.normals[v]).normalize_or(Vec3::Z));
            s.uv0.push(m.uv0.get(v).copied().unwrap_or(Vec2::ZERO));
            if let Some(t) = &mut s.tangents {
                let w = m.tangent(v);
                let xyz = (to_local_vector * w.truncate()).normalize_or(Vec3::X);
                t.push(xyz.extend(if mirrored { -w.w } else { w.w }));
            }
            if let Some(col) = &mut s.colors {
                col.push(m.color(v));
            }
            for (k, l) in lists.iter().enumerate() {
                if let Some(uv) = &mut uv1[k] {
                    let mk = &scene.meshes[l[c / 3].0];
                    uv.push(mk.uv1.as_ref().map_or(Vec2::ZERO, |u| u[ids[k] as usize]));
                }
            }
        }
        s.indices.push(id);
    }
    (s, uv1)
}

/// The vertex attributes instances share.
#[derive(Default)]
struct Shared {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uv0: Vec<Vec2>,
    tangents: Option<Vec<Vec4>>,
    colors: Option<Vec<Vec4>>,
    indices: Vec<u32>,
}

/// A node's own extras object without the keys lumel writes itself.
fn own_extras(raw: Option<&str>) -> Map<String, Value> {
    match raw.and_then(|r| serde_json::from_str(r).ok()) {
        Some(Value::Object(mut map)) => {
            LUMEL_NODE_EXTRAS.iter().for_each(|k| {
                map.remove(*k);
            });
            map
        }
        _ => Map::new(),
    }
}

/// The extras to write: the merged object, or a node's own extras that are not an object.
fn user_extras(raw: Option<&str>, merged: Map<String, Value>) -> gltf::json::Extras {
    match raw.and_then(|r| serde_json::from_str::<Value>(r).ok()) {
        Some(v) if !v.is_object() && merged.is_empty() => serde_json::value::to_raw_value(&v).ok(),
        _ => extras_of(merged),
    }
}
