//! The paper's global lightmap (G.L): every triangle of a batch gets its own square cell of a
//! k×k grid, k a power of two (the paper's precision rule), cells in facet order.

use crate::layout::{Atlas, Ownership, Page};
use crate::AtlasError;
use glam::Vec2;
use lumel_scene::{LightmapFilter, LightmapRef, Mesh, Provenance, Scene};

/// Settings of the paper's G.L grid atlas ([`crate::AtlasSettings::Grid`]).
#[derive(Clone, Copy, Debug)]
pub struct GridSettings {
    /// Texels per side of every page; `None` picks it from the settings below.
    pub atlas_size: Option<u32>,
    /// Smallest cell when the page size is automatic: pages grow past `min_atlas_size` to keep it.
    pub cell_texels: u32,
    /// Smallest automatic page: batches of few triangles get large cells rather than tiny pages.
    pub min_atlas_size: u32,
    /// Largest automatic page size.
    pub max_atlas_size: u32,
    /// Smallest acceptable cell (a triangle needs room for an inset footprint).
    pub min_cell_texels: u32,
    /// Inset of the footprint from the cell border, in texels: bilinear taps (±0.5 texel)
    /// anywhere inside the footprint stay inside the cell.
    pub inset: f32,
}

impl Default for GridSettings {
    fn default() -> Self {
        Self {
            atlas_size: None,
            cell_texels: 32,
            min_atlas_size: 512,
            max_atlas_size: 4096,
            min_cell_texels: 8,
            inset: 1.0,
        }
    }
}

/// The paper's rule: k is the smallest power of two with k² ≥ n (k ≥ ceil(sqrt(n))).
pub fn grid_cells_per_side(n: usize) -> u32 {
    let mut root = (n as f64).sqrt().ceil() as u64;
    while root * root < n as u64 {
        root += 1;
    }
    (root.max(1)).next_power_of_two() as u32
}

/// Lays out the scene in grid mode: one batch (and one page) per material in use.
pub fn layout(scene: &Scene, settings: &GridSettings) -> Result<Atlas, AtlasError> {
    if let Some(s) = settings.atlas_size {
        if !s.is_power_of_two() {
            return Err(AtlasError::NotPowerOfTwo(s));
        }
    }
    let mut out = Scene { meshes: Vec::new(), lightmaps: Vec::new(), ..scene.clone() };
    let mut pages = Vec::new();
    let vertices_in = scene.meshes.iter().map(|m| m.positions.len()).sum();
    for (mi, material) in scene.materials.iter().enumerate() {
        let members: Vec<(usize, &Mesh)> =
            scene.meshes.iter().enumerate().filter(|(_, m)| m.material == mi).collect();
        let triangles: usize = members.iter().map(|(_, m)| m.indices.len() / 3).sum();
        if triangles == 0 {
            continue;
        }
        let k = grid_cells_per_side(triangles);
        let size = match settings.atlas_size {
            Some(s) => s,
            None => (k * settings.cell_texels)
                .next_power_of_two()
                .max(settings.min_atlas_size.next_power_of_two())
                .min(settings.max_atlas_size.max(k)),
        };
        let cell = size / k;
        if cell < settings.min_cell_texels {
            return Err(AtlasError::GridTooFine {
                material: material.name.clone(),
                triangles,
                k,
                max: size,
                cell,
                min: settings.min_cell_texels,
            });
        }
        let batch = out.meshes.len();
        let (mesh, footprints) = clone_into_cells(&members, mi, k, cell, size, settings.inset);
        out.materials[mi].lightmap = Some(LightmapRef { page: pages.len(), intensity: 1.0 });
        out.meshes.push(mesh);
        pages.push(Page {
            width: size,
            height: size,
            batch,
            ownership: Ownership::Grid { k, cell, triangles: triangles as u32 },
            footprints,
            target_texel_size: Vec::new(),
            filter: LightmapFilter::Nearest,
        });
    }
    out.lightmaps = Vec::new();
    let vertices_out = out.meshes.iter().map(|m| m.positions.len()).sum();
    let charts = out.triangle_count();
    let covered_texels =
        pages.iter().map(|p| crate::layout::covered_texels(p.width, p.height, &p.footprints)).sum();
    Ok(Atlas {
        scene: out,
        pages,
        vertices_in,
        vertices_out,
        charts,
        covered_texels,
        uv2: None,
        moving: Vec::new(),
        shadow_cards: 0,
    })
}

/// Merges the meshes of one material into one batch mesh, cloning every vertex per triangle
/// (the paper's answer to shared vertices) and giving each triangle its cell.
fn clone_into_cells(
    members: &[(usize, &Mesh)],
    material: usize,
    k: u32,
    cell: u32,
    size: u32,
    inset: f32,
) -> (Mesh, Vec<[Vec2; 3]>) {
    let mut mesh = Mesh {
        name: members.iter().map(|(_, m)| m.name.as_str()).collect::<Vec<_>>().join("+"),
        material,
        colors: members.iter().any(|(_, m)| m.colors.is_some()).then(Vec::new),
        tangents: members.iter().any(|(_, m)| m.tangents.is_some()).then(Vec::new),
        ..Default::default()
    };
    let mut footprints = Vec::new();
    let mut uv1 = Vec::new();
    let mut provenance = Provenance::default();
    for &(input, m) in members {
        let part = provenance.part(&m.name, m.origin, input);
        for (j, tri) in m.indices.chunks_exact(3).enumerate() {
            provenance.triangles.push([part, j as u32]);
            let i = footprints.len() as u32;
            let origin = Vec2::new(((i % k) * cell) as f32, ((i / k) * cell) as f32);
            let p = [0, 1, 2].map(|c| m.positions[tri[c] as usize]);
            let fp = cell_footprint(p, origin, cell as f32, inset);
            for c in 0..3 {
                let v = tri[c] as usize;
                mesh.indices.push(mesh.positions.len() as u32);
                mesh.positions.push(m.positions[v]);
                mesh.normals.push(m.normals[v]);
                mesh.uv0.push(m.uv0[v]);
                if let Some(c) = &mut mesh.colors {
                    c.push(m.color(v));
                }
                if let Some(t) = &mut mesh.tangents {
                    t.push(m.tangent(v));
                }
                uv1.push(fp[c] / size as f32);
            }
            footprints.push(fp);
        }
    }
    mesh.uv1 = Some(uv1);
    mesh.provenance = Some(Box::new(provenance));
    (mesh, footprints)
}

/// Affine map of a triangle into its cell: the corner at its widest angle goes to the cell's
/// inset top-left corner and the other two along the inset edges, so the footprint is half the
/// inset square whatever the triangle's shape.
fn cell_footprint(p: [glam::Vec3; 3], origin: Vec2, cell: f32, inset: f32) -> [Vec2; 3] {
    // The widest angle is opposite the longest edge.
    let edge = |a: usize, b: usize| p[a].distance_squared(p[b]);
    let opposite = [edge(1, 2), edge(2, 0), edge(0, 1)];
    let apex = (0..3).max_by(|&a, &b| opposite[a].total_cmp(&opposite[b])).unwrap_or(0);
    let (lo, hi) = (inset, cell - inset);
    let mut fp = [Vec2::ZERO; 3];
    fp[apex] = origin + Vec2::new(lo, lo);
    fp[(apex + 1) % 3] = origin + Vec2::new(hi, lo);
    fp[(apex + 2) % 3] = origin + Vec2::new(lo, hi);
    fp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_rule_matches_the_paper() {
        let cases = [(1, 1), (2, 2), (4, 2), (5, 4), (16, 4), (17, 8), (1000, 32)];
        for (n, k) in cases {
            assert_eq!(grid_cells_per_side(n), k, "n = {n}");
        }
    }
}
