//! The scene's geometry on the GPU: one vertex + index buffer per batch (mesh with at least
//! one triangle), drawn with its material by the lightmap pass and into probe faces.

use crate::error::{RenderError, Result};
use crate::passes::lightmap::interface::Vertex;
use glam::{Vec3, Vec4};
use lumel_scene::Scene;
use wgpu::util::DeviceExt;

/// One draw call: a mesh with one material.
pub struct GpuBatch {
    /// The mesh's name (a baked batch is named "a+b+c" after its meshes).
    pub name: String,
    /// [`Vertex`]es.
    pub vertices: wgpu::Buffer,
    /// `u32` indices, whole triangles.
    pub indices: wgpu::Buffer,
    /// Number of indices (3 per triangle).
    pub index_count: u32,
    /// Index into the scene's materials.
    pub material: usize,
    /// For back-to-front ordering of blended batches.
    pub centroid: Vec3,
}

/// Uploads the batches of `scene`: its meshes with triangles, in order, each checked against
/// its vertices and the `material_count` materials.
pub(crate) fn upload_batches(
    dev: &wgpu::Device,
    scene: &Scene,
    material_count: usize,
) -> Result<Vec<GpuBatch>> {
    let mut batches = Vec::with_capacity(scene.meshes.len());
    for (bi, mesh) in scene.meshes.iter().enumerate() {
        if let Some(b) = gpu_batch(dev, bi, mesh, material_count)? {
            batches.push(b);
        }
    }
    Ok(batches)
}

/// The draw call of mesh `bi`; `None` for meshes with no triangle.
pub(crate) fn gpu_batch(
    dev: &wgpu::Device,
    bi: usize,
    mesh: &lumel_scene::Mesh,
    material_count: usize,
) -> Result<Option<GpuBatch>> {
    let bad = |what: String| RenderError::InvalidScene(format!("mesh {bi} '{}': {what}", mesh.name));
    if mesh.material >= material_count {
        return Err(bad(format!("material {} does not exist", mesh.material)));
    }
    let n = mesh.positions.len();
    if let Some(&i) = mesh.indices.iter().find(|&&i| i as usize >= n) {
        return Err(bad(format!("index {i} is past its {n} vertices")));
    }
    if mesh.indices.len() < 3 {
        return Ok(None);
    }
    if mesh.normals.len() != n || mesh.uv0.len() != n || mesh.uv1.as_ref().is_some_and(|u| u.len() != n) {
        log::warn!(
            "mesh '{}': attribute arrays differ in length from positions; missing entries are zero",
            mesh.name
        );
    }
    let vertices: Vec<Vertex> = (0..n)
        .map(|i| Vertex {
            position: mesh.positions[i].to_array(),
            normal: mesh.normals.get(i).copied().unwrap_or(Vec3::Z).to_array(),
            uv0: mesh.uv0.get(i).copied().unwrap_or_default().to_array(),
            uv1: mesh.uv1.as_ref().and_then(|u| u.get(i)).copied().unwrap_or_default().to_array(),
            color: mesh.colors.as_ref().and_then(|c| c.get(i)).copied().unwrap_or(Vec4::ONE).to_array(),
            tangent: mesh.tangents.as_ref().and_then(|t| t.get(i)).copied().unwrap_or(Vec4::ZERO).to_array(),
        })
        .collect();
    let tri_count = mesh.indices.len() / 3;
    let indices = &mesh.indices[..tri_count * 3];
    let centroid = mesh.positions.iter().copied().sum::<Vec3>() / n.max(1) as f32;
    Ok(Some(GpuBatch {
        name: mesh.name.clone(),
        vertices: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        index_count: indices.len() as u32,
        material: mesh.material,
        centroid,
    }))
}
