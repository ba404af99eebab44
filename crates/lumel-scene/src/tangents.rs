//! Tangents for normal mapping, generated with MikkTSpace (the algorithm glTF names for
//! meshes that have a normal texture but no TANGENT).
//!
//! Generated on the raw coordinates of the normal texture's UV set (its `KHR_texture_transform`
//! is not applied, as glTF viewers do): xyz follows +u, the bitangent cross(n, xyz)·w follows +v.
//! A vertex whose corners get different tangents (a UV mirror seam) is split, one copy each.

use crate::{Mesh, Scene};
use glam::{Vec2, Vec3, Vec4};

/// Generates tangents for every mesh without them whose material has a normal texture; a
/// mesh MikkTSpace cannot handle keeps `None`. Returns how many meshes got tangents.
pub fn generate_missing(scene: &mut Scene) -> usize {
    let mut n = 0;
    for mesh in &mut scene.meshes {
        let Some(t) = scene.materials.get(mesh.material).and_then(|m| m.normal_texture) else { continue };
        if mesh.tangents.is_none() && generate(mesh, t.tex_coord) {
            n += 1;
        }
    }
    n
}

/// Sets `mesh.tangents` by MikkTSpace over its positions, normals and UV set `uv_set` (0 or 1),
/// splitting vertices where needed. False (mesh unchanged) when the set is missing or the
/// algorithm fails.
pub fn generate(mesh: &mut Mesh, uv_set: u32) -> bool {
    let n = mesh.positions.len();
    let uvs = match uv_set {
        0 => &mesh.uv0,
        _ => match &mesh.uv1 {
            Some(uv) => uv,
            None => return false,
        },
    };
    if uvs.len() != n || mesh.normals.len() != n || mesh.indices.iter().any(|&i| i as usize >= n) {
        return false;
    }
    let mut g = Geometry {
        positions: &mesh.positions,
        normals: &mesh.normals,
        uvs,
        indices: &mesh.indices,
        corners: vec![Vec4::ZERO; mesh.indices.len()],
    };
    // The crate is a port of C code: contain a panic on odd input rather than pass it on.
    let ok = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| mikktspace::generate_tangents(&mut g)));
    if !matches!(ok, Ok(true)) {
        return false;
    }
    let corners: Vec<Vec4> =
        g.corners.iter().zip(&mesh.indices).map(|(t, &v)| sanitize(*t, mesh.normals[v as usize])).collect();
    apply(mesh, &corners);
    true
}

struct Geometry<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    indices: &'a [u32],
    /// One tangent per triangle corner.
    corners: Vec<Vec4>,
}

impl Geometry<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.indices[3 * face + vert] as usize
    }
}

impl mikktspace::Geometry for Geometry<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)].to_array()
    }

    fn set_tangent_encoded(&mut self, t: [f32; 4], face: usize, vert: usize) {
        if let Some(c) = self.corners.get_mut(3 * face + vert) {
            *c = Vec4::from_array(t);
        }
    }
}

/// A unit tangent with w = ±1; any unit vector perpendicular to `n` where MikkTSpace gave none.
fn sanitize(t: Vec4, n: Vec3) -> Vec4 {
    let w = if t.w < 0.0 { -1.0 } else { 1.0 };
    match t.truncate().try_normalize() {
        Some(xyz) => xyz.extend(w),
        None => n.any_orthonormal_vector().extend(w),
    }
}

/// Stores the corner tangents, giving a vertex one copy per distinct tangent of its corners.
fn apply(mesh: &mut Mesh, corners: &[Vec4]) {
    let n = mesh.positions.len();
    let mut tangents: Vec<Option<Vec4>> = vec![None; n];
    // Extra copies: (original vertex, tangent, new index).
    let mut copies: Vec<Vec<(Vec4, u32)>> = vec![Vec::new(); n];
    let mut next = n as u32;
    let same = |a: Vec4, b: Vec4| a.w == b.w && a.truncate().dot(b.truncate()) > 0.9999;
    for (k, &t) in corners.iter().enumerate() {
        let v = mesh.indices[k] as usize;
        match tangents[v] {
            None => tangents[v] = Some(t),
            Some(first) if same(first, t) => {}
            Some(_) => {
                let index = match copies[v].iter().find(|(c, _)| same(*c, t)) {
                    Some(&(_, i)) => i,
                    None => {
                        copies[v].push((t, next));
                        next += 1;
                        next - 1
                    }
                };
                mesh.indices[k] = index;
            }
        }
    }
    let mut out: Vec<Vec4> = tangents
        .iter()
        .enumerate()
        .map(|(v, t)| t.unwrap_or_else(|| sanitize(Vec4::ZERO, mesh.normals[v])))
        .collect();
    let mut extra: Vec<(u32, usize, Vec4)> =
        copies.iter().enumerate().flat_map(|(v, c)| c.iter().map(move |&(t, i)| (i, v, t))).collect();
    extra.sort_by_key(|e| e.0);
    for (_, v, t) in extra {
        mesh.positions.push(mesh.positions[v]);
        mesh.normals.push(mesh.normals[v]);
        let u = mesh.uv0.get(v).copied().unwrap_or_default();
        mesh.uv0.push(u);
        if let Some(uv1) = &mut mesh.uv1 {
            let u = uv1.get(v).copied().unwrap_or_default();
            uv1.push(u);
        }
        if let Some(c) = &mut mesh.colors {
            let colour = c.get(v).copied().unwrap_or(Vec4::ONE);
            c.push(colour);
        }
        out.push(t);
    }
    mesh.tangents = Some(out);
}
