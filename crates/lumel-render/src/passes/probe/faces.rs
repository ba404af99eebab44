//! Cube face geometry, on the CPU: faces follow the Vulkan/wgpu order +X, −X, +Y, −Y, +Z, −Z
//! and its face selection table (Vulkan spec, "Cube Map Face Selection"): texel (s, t), t down
//! the rows, of face +X looks along (1, −tc, −sc) with sc = 2s − 1, tc = 2t − 1. So on the side
//! faces the image's up is +Y (wgpu's framebuffer row 0 is the top; OpenGL's "up = −Y" is for
//! its bottom-up rows), +Y's up is −Z, −Y's is +Z. That basis is mirrored, so faces are drawn
//! with clockwise front faces
//! ([`MaterialPipelines::mirrored`](crate::passes::lightmap::pipelines::MaterialPipelines)).

use glam::{Mat4, Vec2, Vec3, Vec4};

/// Near plane of a probe face's projection, metres.
pub(crate) const ZNEAR: f32 = 0.02;
/// Far plane of a probe face's projection, metres.
pub(crate) const ZFAR: f32 = 1000.0;

/// Face `f`'s (forward, right, up) per the Vulkan face selection table.
pub fn face_basis(face: u32) -> (Vec3, Vec3, Vec3) {
    match face {
        0 => (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        1 => (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        2 => (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        3 => (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        4 => (Vec3::Z, Vec3::X, Vec3::Y),
        _ => (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    }
}

/// The direction of texel coordinates `st` ∈ [0, 1]² (t down the rows) on face `face`: the
/// Vulkan face selection table inverted (unnormalised).
pub fn cube_direction(face: u32, st: Vec2) -> Vec3 {
    let (sc, tc) = (2.0 * st.x - 1.0, 2.0 * st.y - 1.0);
    match face {
        0 => Vec3::new(1.0, -tc, -sc),
        1 => Vec3::new(-1.0, -tc, sc),
        2 => Vec3::new(sc, 1.0, tc),
        3 => Vec3::new(sc, -1.0, -tc),
        4 => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
    }
}

/// 90° view-projection of face `face` seen from `position` (a mirroring basis).
pub fn face_view_proj(face: u32, position: Vec3) -> Mat4 {
    let (f, r, u) = face_basis(face);
    let b = -f;
    let view = Mat4::from_cols(
        Vec4::new(r.x, u.x, b.x, 0.0),
        Vec4::new(r.y, u.y, b.y, 0.0),
        Vec4::new(r.z, u.z, b.z, 0.0),
        Vec4::new(-r.dot(position), -u.dot(position), -b.dot(position), 1.0),
    );
    Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, ZNEAR, ZFAR) * view
}

/// The box-projected lookup direction (CPU mirror of the shader): `r` from `p` to the far side
/// of the box, minus the probe position. `None` when `p` is outside the box.
pub fn box_projected(p: Vec3, r: Vec3, probe: Vec3, lo: Vec3, hi: Vec3) -> Option<Vec3> {
    if !(p.cmpge(lo).all() && p.cmple(hi).all()) {
        return None;
    }
    let rs = Vec3::select(r.abs().cmplt(Vec3::splat(1e-6)), Vec3::splat(1e-6), r);
    let far = ((hi - p) / rs).max((lo - p) / rs);
    Some(p + r * far.min_element() - probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_matrices_follow_the_vulkan_table() {
        let dir = |f: u32, s: f32, t: f32| cube_direction(f, Vec2::new(s, t));
        let p = Vec3::new(0.5, -2.0, 3.0);
        for f in 0..6 {
            for (s, t) in [(0.5, 0.5), (0.1, 0.3), (0.8, 0.9)] {
                let clip = face_view_proj(f, p) * (p + dir(f, s, t) * 2.0).extend(1.0);
                let ndc = clip.truncate() / clip.w;
                let got = Vec2::new((ndc.x + 1.0) * 0.5, (1.0 - ndc.y) * 0.5);
                assert!(got.distance(Vec2::new(s, t)) < 1e-5, "face {f} ({s}, {t}) → {got}");
                assert!(ndc.z > 0.0 && ndc.z < 1.0);
            }
        }
    }

    #[test]
    fn box_projection_points_at_the_box_hit() {
        let (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
        let p = Vec3::new(0.5, -0.5, 0.0);
        let r = Vec3::new(1.0, 1.0, 0.0).normalize();
        // Exits through x = 1 at (1, 0, 0); probe at (0, 0.5, 0).
        let d = box_projected(p, r, Vec3::new(0.0, 0.5, 0.0), lo, hi).unwrap();
        assert!(d.distance(Vec3::new(1.0, -0.5, 0.0)) < 1e-5, "{d}");
        assert!(box_projected(Vec3::splat(2.0), r, Vec3::ZERO, lo, hi).is_none());
        // An axis-aligned ray: the zero components never win.
        let d = box_projected(Vec3::ZERO, Vec3::Z, Vec3::ZERO, lo, hi).unwrap();
        assert!(d.distance(Vec3::Z) < 1e-5, "{d}");
    }
}
