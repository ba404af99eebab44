//! Draw batches of a file's objects: the meshes that came from its nodes merged per material,
//! and the world transforms of the nodes they came from.

use crate::model::{AlphaMode, Mesh, Scene};
use glam::Mat4;

impl Scene {
    /// The world transform of node `i` of [`Scene::nodes`].
    pub fn node_world(&self, i: usize) -> Mat4 {
        let mut m = self.nodes[i].local();
        let mut at = self.nodes[i].parent;
        // Parents come first, so the walk ends; the bound guards a malformed list.
        for _ in 0..self.nodes.len() {
            let Some(p) = at else { break };
            m = self.nodes[p].local() * m;
            at = self.nodes[p].parent;
        }
        m
    }
}

/// The meshes of `scene` that came from the file's nodes ([`Mesh::origin`]) merged per material
/// into one mesh each, at the place of the material's first: what a renderer draws in one
/// call per batch. A mesh built in code, one that moves, one a probe leaves out and one with
/// an alpha-blended material (drawn sorted) stay meshes of their own.
pub fn merge_batches(scene: &Scene) -> Vec<Mesh> {
    let alone = |m: &Mesh| {
        m.origin.is_none()
            || scene.motion_of(&m.name).is_some()
            || scene.probes.iter().any(|p| p.exclude.as_deref() == Some(m.name.as_str()))
            || scene.materials.get(m.material).is_none_or(|x| x.alpha_mode == AlphaMode::Blend)
    };
    let mut out: Vec<Mesh> = Vec::new();
    let mut batch_of: Vec<Option<usize>> = vec![None; scene.materials.len()];
    for m in &scene.meshes {
        if alone(m) {
            out.push(m.clone());
            continue;
        }
        match batch_of[m.material] {
            Some(b) => append(&mut out[b], m),
            None => {
                batch_of[m.material] = Some(out.len());
                out.push(Mesh { origin: None, ..m.clone() });
            }
        }
    }
    out
}

/// Appends `m`'s vertices and triangles to `batch`, filling attributes one side lacks.
fn append(batch: &mut Mesh, m: &Mesh) {
    let n = batch.positions.len();
    let own = m.positions.len();
    match (&mut batch.uv1, &m.uv1) {
        (Some(a), Some(b)) => a.extend_from_slice(b),
        (Some(a), None) => a.extend(std::iter::repeat_n(glam::Vec2::ZERO, own)),
        (None, Some(b)) => {
            let mut a = vec![glam::Vec2::ZERO; n];
            a.extend_from_slice(b);
            batch.uv1 = Some(a);
        }
        (None, None) => {}
    }
    if batch.colors.is_some() || m.colors.is_some() {
        let mut c: Vec<_> = (0..n).map(|v| batch.color(v)).collect();
        c.extend((0..own).map(|v| m.color(v)));
        batch.colors = Some(c);
    }
    if batch.tangents.is_some() || m.tangents.is_some() {
        let mut t: Vec<_> = (0..n).map(|v| batch.tangent(v)).collect();
        t.extend((0..own).map(|v| m.tangent(v)));
        batch.tangents = Some(t);
    }
    batch.positions.extend_from_slice(&m.positions);
    batch.normals.extend_from_slice(&m.normals);
    batch.uv0.extend_from_slice(&m.uv0);
    batch.indices.extend(m.indices.iter().map(|&i| i + n as u32));
    if batch.name != m.name {
        batch.name = format!("{}+{}", batch.name, m.name);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Origin;
    use crate::model::Material;
    use glam::{Vec2, Vec3, Vec4};

    fn tri(name: &str, material: usize, node: Option<usize>, x: f32) -> Mesh {
        Mesh {
            name: name.into(),
            material,
            positions: vec![Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 0.0, 0.0), Vec3::new(x, 1.0, 0.0)],
            normals: vec![Vec3::Z; 3],
            uv0: vec![Vec2::ZERO; 3],
            uv1: Some(vec![Vec2::new(x, 0.5); 3]),
            indices: vec![0, 1, 2],
            origin: node.map(|node| Origin { node, primitive: 0 }),
            ..Default::default()
        }
    }

    #[test]
    fn a_files_meshes_merge_per_material_and_the_rest_stay_apart() {
        let mut scene = Scene { materials: vec![Material::default(); 2], ..Default::default() };
        let mut coloured = tri("b", 0, Some(1), 2.0);
        coloured.colors = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3]);
        scene.meshes =
            vec![tri("a", 0, Some(0), 0.0), tri("x", 1, Some(2), 4.0), coloured, tri("code", 0, None, 6.0)];
        let merged = merge_batches(&scene);
        let names: Vec<&str> = merged.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["a+b", "x", "code"]);
        let ab = &merged[0];
        assert_eq!(ab.indices, [0, 1, 2, 3, 4, 5]);
        assert_eq!(ab.positions[3], Vec3::new(2.0, 0.0, 0.0));
        assert_eq!(ab.uv1.as_ref().unwrap()[4], Vec2::new(2.0, 0.5));
        // A mesh without colours reads as white beside one with them.
        assert_eq!(
            ab.colors.as_ref().unwrap()[..],
            [Vec4::ONE, Vec4::ONE, Vec4::ONE, Vec4::X + Vec4::W, Vec4::X + Vec4::W, Vec4::X + Vec4::W]
        );
        assert!(ab.origin.is_none(), "a merged batch is no one node's");
    }
}
