//! The content hash of a scene: SHA-256 over everything a bake reads or writes back out
//! (meshes, materials, textures, lights, cameras, sky, probes, motions, billboards, nodes,
//! existing lightmaps), not the path it was read from, so the same file under another mount point has the same hash.

use lumel_scene::Scene;
use sha2::{Digest, Sha256};
use std::fmt::Write;

/// Feeds formatted text to the hash without building the string.
struct HashWriter(Sha256);

impl Write for HashWriter {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.0.update(s.as_bytes());
        Ok(())
    }
}

/// Hex SHA-256 of the scene's content. Fields go in by their `Debug` form (exact for floats:
/// the shortest text that reads back as the same bits), so a field added to a mesh or material
/// is covered without a change here; a field added to `Scene` itself must be listed (the
/// destructuring below fails to compile until it is).
pub fn scene_hash(scene: &Scene) -> String {
    let mut w = HashWriter(Sha256::new());
    let Scene {
        name,
        source: _,
        meshes,
        materials,
        textures,
        lights,
        cameras,
        lightmaps,
        sky,
        degenerate_triangles,
        skipped_primitives,
        probes,
        motions,
        billboards,
        nodes,
        probe_volumes,
        probe_points,
        probe_lit,
        light_probes,
    } = scene;
    // Writing into the hash cannot fail.
    let _ = write!(
        w,
        "{name:?}{meshes:?}{materials:?}{textures:?}{lights:?}{cameras:?}{lightmaps:?}{sky:?}\
         {degenerate_triangles}/{skipped_primitives}{probes:?}{motions:?}{billboards:?}{nodes:?}\
         {probe_volumes:?}{probe_points:?}{probe_lit:?}{light_probes:?}"
    );
    super::format::hex(&w.0.finalize())
}
