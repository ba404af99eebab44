//! Geometry checks and clean-up shared by the glTF and OBJ importers.

use crate::{Error, Result};
use glam::{Vec3, Vec4};
use lumel_scene::{Mesh, Scene};
use std::path::Path;

/// Triangles smaller than this fraction of the scene extent squared count as zero-area.
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// Fails on the first vertex with a NaN or infinite component.
pub(crate) fn check_finite(path: &Path, what: &str, values: &[Vec3]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let v = values[i];
            Err(Error::invalid(path, format!("{what}: vertex {i} is not finite ({}, {}, {})", v.x, v.y, v.z)))
        }
    }
}

/// Fails on the first index that does not name one of `vertex_count` vertices.
pub(crate) fn check_indices(path: &Path, what: &str, indices: &[u32], vertex_count: usize) -> Result<()> {
    if let Some(i) = indices.iter().position(|&ix| ix as usize >= vertex_count) {
        return Err(Error::invalid(
            path,
            format!(
                "{what}: index {} at position {i} is out of range of {vertex_count} vertices",
                indices[i]
            ),
        ));
    }
    if !indices.len().is_multiple_of(3) {
        return Err(Error::invalid(
            path,
            format!("{what}: index count {} is not a multiple of 3", indices.len()),
        ));
    }
    Ok(())
}

/// COLOR_0 values (`n` = 3 or 4 floats per vertex, integers already normalised) as linear
/// RGBA, alpha 1 for RGB colours.
pub(crate) fn rgba_colors(values: &[f32], n: usize) -> Vec<Vec4> {
    match n {
        4 => values.chunks_exact(4).map(Vec4::from_slice).collect(),
        _ => values.chunks_exact(3).map(|c| Vec4::new(c[0], c[1], c[2], 1.0)).collect(),
    }
}

/// Area-weighted vertex normals (unnormalised cross products summed per corner).
pub(crate) fn area_weighted_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        sums[a] += n;
        sums[b] += n;
        sums[c] += n;
    }
    // A vertex touched only by zero-area triangles has no direction; +Z keeps it unit length.
    sums.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect()
}

/// Renormalises `mesh.normals`, computing them when absent and patching zero-length ones.
pub(crate) fn finish_normals(mesh: &mut Mesh) {
    let computed = area_weighted_normals(&mesh.positions, &mesh.indices);
    if mesh.normals.len() != mesh.positions.len() {
        mesh.normals = computed;
        return;
    }
    for (n, c) in mesh.normals.iter_mut().zip(computed) {
        *n = n.try_normalize().unwrap_or(c);
    }
}

/// Drops zero-area triangles from every mesh, then meshes left with none.
/// Returns how many triangles were dropped.
pub(crate) fn drop_degenerate(scene: &mut Scene) -> usize {
    let extent2 = scene.bounds().map(|(lo, hi)| (hi - lo).as_dvec3().length_squared()).unwrap_or(0.0);
    let threshold = DEGENERATE_RELATIVE_AREA * extent2;
    let mut dropped = 0;
    for mesh in &mut scene.meshes {
        let p = &mesh.positions;
        let before = mesh.indices.len() / 3;
        let kept: Vec<u32> = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| {
                let [a, b, c] = [t[0], t[1], t[2]].map(|i| p[i as usize].as_dvec3());
                let area = 0.5 * (b - a).cross(c - a).length();
                area > 0.0 && area >= threshold
            })
            .flatten()
            .copied()
            .collect();
        dropped += before - kept.len() / 3;
        mesh.indices = kept;
    }
    scene.meshes.retain(|m| !m.indices.is_empty());
    dropped
}

/// Swaps the last two corners of every triangle (mirroring transforms turn faces inside out).
pub(crate) fn flip_winding(indices: &mut [u32]) {
    for t in indices.chunks_exact_mut(3) {
        t.swap(1, 2);
    }
}
