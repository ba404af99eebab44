//! Billboards that cast baked shadows: each instance of a `cast_shadows` set stands in the
//! bake as two crossed vertical cards textured with the sheet's first frame and alpha-tested,
//! so a tree's shadow has its crown's holes. The cards are casters only: the atlas gives them
//! no texels and the baked scene drops them again.

use glam::{Vec2, Vec3};
use lumel_scene::{AlphaMode, BillboardBlend, Material, Mesh, Orientation, Scene, TextureRef, UvTransform};

/// The cards of `scene`'s shadow-casting sets: one mesh and one material per set.
pub fn shadow_cards(scene: &Scene) -> (Vec<Mesh>, Vec<Material>) {
    let (mut meshes, mut materials) = (Vec::new(), Vec::new());
    for set in scene.billboards.iter().filter(|s| s.cast_shadows && !s.instances.is_empty()) {
        if set.validate(scene.textures.len()).is_err() {
            continue;
        }
        let cutoff = match set.blend {
            BillboardBlend::AlphaTest(c) => c,
            _ => 0.5,
        };
        let (lo, hi) = lumel_scene::frame_rect(0, set.cols, set.rows);
        let up = match set.orientation {
            Orientation::Cylindrical(a) => a.normalize_or(Vec3::Y),
            Orientation::Spherical => Vec3::Y,
        };
        let mut mesh = Mesh {
            name: format!("{} (shadow cards)", set.name),
            material: scene.materials.len() + materials.len(),
            ..Default::default()
        };
        for b in &set.instances {
            // Cylindrical sets stand on their position, spherical ones are centred on it.
            let foot = match set.orientation {
                Orientation::Cylindrical(_) => b.position,
                Orientation::Spherical => b.position - up * (b.size.y * 0.5),
            };
            // Upright cards along x and z (the sheet's left edge towards −x).
            let across = up.cross(Vec3::Z).try_normalize().unwrap_or_else(|| up.cross(Vec3::X).normalize());
            for side in [across, up.cross(across)] {
                let n = side.cross(up);
                let base = mesh.positions.len() as u32;
                let half = side * (b.size.x * 0.5);
                let top = up * b.size.y;
                mesh.positions.extend([foot - half, foot + half, foot + half + top, foot - half + top]);
                mesh.normals.extend([n; 4]);
                // Image rows run down: the card's top reads the frame's top row.
                mesh.uv0.extend([Vec2::new(lo.x, hi.y), hi, Vec2::new(hi.x, lo.y), lo]);
                mesh.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        meshes.push(mesh);
        materials.push(Material {
            name: format!("{} (shadow cards)", set.name),
            base_color: set.tint,
            base_color_texture: Some(TextureRef {
                texture: set.sheet,
                tex_coord: 0,
                transform: UvTransform::default(),
            }),
            alpha_mode: AlphaMode::Mask(cutoff),
            double_sided: true,
            ..Default::default()
        });
    }
    (meshes, materials)
}
