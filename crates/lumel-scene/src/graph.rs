//! The file's scene graph, kept through the bake: nodes with their names, local transforms,
//! parents and extras, and for every mesh where in that graph its triangles came from.
//!
//! The stages bake world-space [`crate::Mesh`]es that the atlas merges into draw batches. A mesh
//! read from a file carries its [`Origin`] (node and primitive); a batch carries its
//! [`Provenance`] (per triangle, the input mesh and triangle it is). From those the writer
//! gives every node back its own primitives, so a user's objects leave the bake as they came.

use glam::{Mat4, Quat, Vec3};

/// A node of the file's hierarchy, as the file had it.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The node's name (`None` when the file gave it none).
    pub name: Option<String>,
    /// Index of the parent in [`crate::Scene::nodes`]; `None` for a root. Parents come first.
    pub parent: Option<usize>,
    /// Translation relative to the parent (metres).
    pub translation: Vec3,
    /// Rotation relative to the parent.
    pub rotation: Quat,
    /// Scale relative to the parent.
    pub scale: Vec3,
    /// The node's glTF mesh (its index in the file): nodes with the same one are instances.
    pub mesh: Option<usize>,
    /// The name of the node's glTF mesh.
    pub mesh_name: Option<String>,
    /// The light on this node, an index into [`crate::Scene::lights`].
    pub light: Option<usize>,
    /// The camera on this node, an index into [`crate::Scene::cameras`].
    pub camera: Option<usize>,
    /// The reflection probe on this node, an index into [`crate::Scene::probes`].
    pub probe: Option<usize>,
    /// The node's `extras`, as JSON text.
    pub extras: Option<String>,
}

impl Default for Node {
    fn default() -> Self {
        Self {
            name: None,
            parent: None,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
            mesh: None,
            mesh_name: None,
            light: None,
            camera: None,
            probe: None,
            extras: None,
        }
    }
}

impl Node {
    /// The node's transform relative to its parent.
    pub fn local(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Where a mesh came from in the file: node [`Origin::node`] of [`crate::Scene::nodes`], primitive
/// [`Origin::primitive`] of that node's mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Origin {
    /// Index into [`crate::Scene::nodes`].
    pub node: usize,
    /// The primitive's index in its glTF mesh.
    pub primitive: usize,
}

/// One input mesh merged into a batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// The input mesh's name ([`crate::Mesh::name`]).
    pub name: String,
    /// The input mesh's place in the file, if it came from one.
    pub origin: Option<Origin>,
    /// The input mesh's index among the meshes the atlas was given.
    pub input: usize,
}

/// Which input mesh, and which of its triangles, each triangle of a batch is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Provenance {
    /// The input meshes of the batch.
    pub parts: Vec<Part>,
    /// Per batch triangle: (index into `parts`, triangle index in that input mesh).
    pub triangles: Vec<[u32; 2]>,
}

impl Provenance {
    /// The index in [`Provenance::parts`] of input mesh `input` (named `name`, from
    /// `origin`), added if new.
    pub fn part(&mut self, name: &str, origin: Option<Origin>, input: usize) -> u32 {
        // Triangles come chart by chart, mostly from one mesh: look at the last part first.
        let last = self.parts.len().checked_sub(1).filter(|&l| self.parts[l].input == input);
        let found = last.or_else(|| self.parts.iter().position(|p| p.input == input));
        let i = found.unwrap_or_else(|| {
            self.parts.push(Part { name: name.to_string(), origin, input });
            self.parts.len() - 1
        });
        i as u32
    }
}
