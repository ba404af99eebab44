//! Mesh builders for the built-in scenes.
//!
//! Every triangle is wound counter-clockwise seen from the side its vertex normals face (the
//! renderer culls back faces): [`MeshBuilder::tri`] orients each triangle from its normals, so
//! builders only have to get the normals right. UVs are in metres ("world-ish"), so tiling
//! textures keep their scale; materials scale them with their texture transform.

use glam::{Vec2, Vec3};
use lumel_scene::Mesh;
use std::f32::consts::PI;

/// A mesh under construction: vertices and triangles added by the shape methods, then
/// [`MeshBuilder::finish`]ed into a [`Mesh`].
#[derive(Clone, Debug, Default)]
pub struct MeshBuilder {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Vertex UVs (TEXCOORD_0), metres for the built-in textures.
    pub uv0: Vec<Vec2>,
    /// Three indices per triangle.
    pub indices: Vec<u32>,
}

impl MeshBuilder {
    /// Adds a vertex (the normal normalised) and returns its index.
    pub fn vertex(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.positions.push(p);
        self.normals.push(n.normalize());
        self.uv0.push(uv);
        (self.positions.len() - 1) as u32
    }

    /// Adds a triangle wound to agree with its vertex normals; drops it if it has no area.
    pub fn tri(&mut self, a: u32, b: u32, c: u32) {
        let [pa, pb, pc] = [a, b, c].map(|i| self.positions[i as usize]);
        let g = (pb - pa).cross(pc - pa);
        if g.length_squared() < 1e-14 {
            return;
        }
        let n: Vec3 = [a, b, c].iter().map(|&i| self.normals[i as usize]).sum();
        if g.dot(n) >= 0.0 {
            self.indices.extend([a, b, c]);
        } else {
            self.indices.extend([a, c, b]);
        }
    }

    /// Quad `a b c d` given in outline order, split along `a–c`.
    pub fn quad(&mut self, v: [u32; 4]) {
        self.tri(v[0], v[1], v[2]);
        self.tri(v[0], v[2], v[3]);
    }

    /// A flat convex polygon (outline order), its normal the side `outward` points to.
    pub fn polygon(&mut self, pts: &[Vec3], outward: Vec3) {
        let mut n = newell(pts);
        if n.dot(outward) < 0.0 {
            n = -n;
        }
        let v: Vec<u32> = pts.iter().map(|&p| self.vertex(p, n, planar_uv(p, n))).collect();
        for i in 1..v.len() - 1 {
            self.tri(v[0], v[i], v[i + 1]);
        }
    }

    /// The planar patch `o + s·eu + t·ev` (s, t ∈ [0, 1]) facing `outward`, split into cells no
    /// longer than `cell` metres: the grid atlas gives every triangle one lightmap cell, so big
    /// faces need many triangles to resolve shadows.
    pub fn rect(&mut self, o: Vec3, eu: Vec3, ev: Vec3, outward: Vec3, cell: f32) {
        self.rect_uv(o, eu, ev, outward, cell, planar_uv);
    }

    /// [`Self::rect`] with UVs from `uv(position, normal)`.
    pub fn rect_uv(
        &mut self,
        o: Vec3,
        eu: Vec3,
        ev: Vec3,
        outward: Vec3,
        cell: f32,
        uv: impl Fn(Vec3, Vec3) -> Vec2,
    ) {
        let mut n = eu.cross(ev).normalize();
        if n.dot(outward) < 0.0 {
            n = -n;
        }
        let nu = (eu.length() / cell).ceil().max(1.0) as u32;
        let nv = (ev.length() / cell).ceil().max(1.0) as u32;
        let base = self.positions.len() as u32;
        for j in 0..=nv {
            for i in 0..=nu {
                let p = o + eu * (i as f32 / nu as f32) + ev * (j as f32 / nv as f32);
                self.vertex(p, n, uv(p, n));
            }
        }
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let a = base + j * row + i;
                // Alternate the diagonal so the cell pattern has no directional bias.
                if (i + j) % 2 == 0 {
                    self.quad([a, a + 1, a + row + 1, a + row]);
                } else {
                    self.quad([a + 1, a + row + 1, a + row, a]);
                }
            }
        }
    }

    /// Axis-aligned box; `faces` picks which of −x, +x, −y, +y, −z, +z to emit (hidden faces
    /// would only waste lightmap cells).
    pub fn cuboid(&mut self, lo: Vec3, hi: Vec3, faces: Faces, cell: f32) {
        let d = hi - lo;
        let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
        let sides = [
            (Faces::NX, lo, y, z, -Vec3::X),
            (Faces::PX, lo + x, y, z, Vec3::X),
            (Faces::NY, lo, x, z, -Vec3::Y),
            (Faces::PY, lo + y, x, z, Vec3::Y),
            (Faces::NZ, lo, x, y, -Vec3::Z),
            (Faces::PZ, lo + z, x, y, Vec3::Z),
        ];
        for (f, o, eu, ev, n) in sides {
            if faces.0 & f.0 != 0 {
                self.rect(o, eu, ev, n, cell);
            }
        }
    }

    /// Smooth vertical cylinder side (no caps), `rings` bands high. UV: arc length, −height.
    pub fn cylinder(&mut self, base: Vec3, r: f32, h: f32, seg: u32, rings: u32) {
        let start = self.positions.len() as u32;
        for j in 0..=rings {
            let y = h * j as f32 / rings as f32;
            for i in 0..=seg {
                let a = 2.0 * PI * i as f32 / seg as f32;
                let n = Vec3::new(a.cos(), 0.0, a.sin());
                let p = base + n * r + Vec3::Y * y;
                self.vertex(p, n, Vec2::new(r * a, -p.y));
            }
        }
        let row = seg + 1;
        for j in 0..rings {
            for i in 0..seg {
                let a = start + j * row + i;
                self.quad([a, a + 1, a + row + 1, a + row]);
            }
        }
    }

    /// Flat horizontal ring between radii `r0 < r1` at `centre`, facing up or down.
    /// `phase` turns the first corner (an octagon with a side facing +x: π/8).
    pub fn annulus(&mut self, centre: Vec3, r0: f32, r1: f32, seg: u32, phase: f32, up: bool) {
        let n = if up { Vec3::Y } else { -Vec3::Y };
        for i in 0..seg {
            let [a0, a1] = [i, i + 1].map(|k| phase + 2.0 * PI * k as f32 / seg as f32);
            let d0 = Vec3::new(a0.cos(), 0.0, a0.sin());
            let d1 = Vec3::new(a1.cos(), 0.0, a1.sin());
            let pts = [centre + d0 * r0, centre + d0 * r1, centre + d1 * r1, centre + d1 * r0];
            let v = pts.map(|p| self.vertex(p, n, planar_uv(p, n)));
            self.quad(v);
        }
    }

    /// Flat-shaded vertical prism side of `seg` faces between radii (frustum when they differ),
    /// facing outward, or inward when `inward` (a basin's inner wall).
    #[allow(clippy::too_many_arguments)]
    pub fn prism(&mut self, c: Vec3, r0: f32, r1: f32, h: f32, seg: u32, phase: f32, inward: bool) {
        for i in 0..seg {
            let [a0, a1] = [i, i + 1].map(|k| phase + 2.0 * PI * k as f32 / seg as f32);
            let d0 = Vec3::new(a0.cos(), 0.0, a0.sin());
            let d1 = Vec3::new(a1.cos(), 0.0, a1.sin());
            let up = Vec3::Y * h;
            let pts = [c + d0 * r0, c + d1 * r0, c + d1 * r1 + up, c + d0 * r1 + up];
            let out = (d0 + d1) * if inward { -1.0 } else { 1.0 };
            self.polygon(&pts, out);
        }
    }

    /// Flat horizontal regular polygon (a disc of `seg` sides) facing up or down.
    pub fn disc(&mut self, centre: Vec3, r: f32, seg: u32, phase: f32, up: bool) {
        let pts: Vec<Vec3> = (0..seg)
            .map(|k| {
                let a = phase + 2.0 * PI * k as f32 / seg as f32;
                centre + Vec3::new(a.cos(), 0.0, a.sin()) * r
            })
            .collect();
        self.polygon(&pts, if up { Vec3::Y } else { -Vec3::Y });
    }

    /// Adds `other`'s vertices and triangles.
    pub fn append(&mut self, other: &MeshBuilder) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.uv0.extend_from_slice(&other.uv0);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }

    /// Triangles so far.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }

    /// The mesh `name` of material `material`: no lightmap UV, colours or tangents.
    pub fn finish(self, name: &str, material: usize) -> Mesh {
        Mesh {
            name: name.to_string(),
            material,
            positions: self.positions,
            normals: self.normals,
            uv0: self.uv0,
            uv1: None,
            colors: None,
            tangents: None,
            indices: self.indices,
            texel_size: None,
            ..Default::default()
        }
    }
}

/// Which faces of a [`MeshBuilder::cuboid`] to emit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Faces(
    /// One bit a face, in the order −x, +x, −y, +y, −z, +z.
    pub u8,
);

impl Faces {
    /// The −x face.
    pub const NX: Faces = Faces(1);
    /// The +x face.
    pub const PX: Faces = Faces(2);
    /// The −y face (the bottom).
    pub const NY: Faces = Faces(4);
    /// The +y face (the top).
    pub const PY: Faces = Faces(8);
    /// The −z face.
    pub const NZ: Faces = Faces(16);
    /// The +z face.
    pub const PZ: Faces = Faces(32);
    /// All six faces.
    pub const ALL: Faces = Faces(63);
    /// All but the bottom (resting on something).
    pub const NO_BOTTOM: Faces = Faces(63 & !4);
    /// Only the four sides.
    pub const SIDES: Faces = Faces(1 | 2 | 16 | 32);

    /// These faces and `o`'s.
    pub const fn with(self, o: Faces) -> Faces {
        Faces(self.0 | o.0)
    }

    /// These faces less `o`'s.
    pub const fn without(self, o: Faces) -> Faces {
        Faces(self.0 & !o.0)
    }
}

/// A vertical frame for arcades: `along` the arcade, `across` toward the courtyard, y up.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// The frame's origin, world space (metres).
    pub origin: Vec3,
    /// Unit horizontal direction along the arcade.
    pub along: Vec3,
    /// Unit horizontal direction across it, toward the courtyard.
    pub across: Vec3,
}

impl Frame {
    /// The point `s` along, `y` up and `t` across, in world space.
    pub fn p(&self, s: f32, y: f32, t: f32) -> Vec3 {
        self.origin + self.along * s + Vec3::Y * y + self.across * t
    }

    /// The vector `s` along, `y` up and `t` across, in world space.
    pub fn v(&self, s: f32, y: f32, t: f32) -> Vec3 {
        self.along * s + Vec3::Y * y + self.across * t
    }
}

/// A semicircular arch ring (voussoirs) between radii `r_in` (intrados) and `r_out`
/// (extrados), springing at (`s`, `y`) in `f`, `half_depth` either side of the wall plane.
/// Intrados and extrados are smooth, the two faces flat; the springing ends rest on capitals.
#[allow(clippy::too_many_arguments)]
pub fn arch_ring(
    b: &mut MeshBuilder,
    f: &Frame,
    s: f32,
    y: f32,
    r_in: f32,
    r_out: f32,
    half_depth: f32,
    seg: u32,
) {
    let dir = |a: f32| f.v(a.cos(), a.sin(), 0.0);
    let at = |r: f32, a: f32, t: f32| f.p(s + r * a.cos(), y + r * a.sin(), t);
    for (r, sign) in [(r_in, -1.0f32), (r_out, 1.0)] {
        let start = b.positions.len() as u32;
        for i in 0..=seg {
            let a = PI * i as f32 / seg as f32;
            for t in [-half_depth, half_depth] {
                b.vertex(at(r, a, t), dir(a) * sign, Vec2::new(r * a, t));
            }
        }
        for i in 0..seg {
            let k = start + 2 * i;
            b.quad([k, k + 1, k + 3, k + 2]);
        }
    }
    for t in [-half_depth, half_depth] {
        let out = f.across * t.signum();
        for i in 0..seg {
            let [a0, a1] = [i, i + 1].map(|k| PI * k as f32 / seg as f32);
            b.polygon(&[at(r_in, a0, t), at(r_out, a0, t), at(r_out, a1, t), at(r_in, a1, t)], out);
        }
    }
}

/// The wall (spandrels) of one arcade bay above the springing line `y`: the rectangle
/// `s ± half_w` × `y..top`, minus the half disc of radius `r` about (`s`, `y`); front and back
/// faces only (ends and top abut piers, neighbours and the roof).
#[allow(clippy::too_many_arguments)]
pub fn spandrel(
    b: &mut MeshBuilder,
    f: &Frame,
    s: f32,
    y: f32,
    half_w: f32,
    top: f32,
    r: f32,
    half_depth: f32,
    seg: u32,
) {
    let h = top - y;
    let corner = h.atan2(half_w);
    // Include the corner directions so every outer piece lies on one side of the rectangle.
    let mut angles: Vec<f32> = (0..=seg).map(|i| PI * i as f32 / seg as f32).collect();
    for c in [corner, PI - corner] {
        if angles.iter().all(|a| (a - c).abs() > 1e-3) {
            angles.push(c);
        }
    }
    angles.sort_by(f32::total_cmp);
    let ring = |a: f32| (r * a.cos(), r * a.sin());
    let edge = |a: f32| {
        let (c, sn) = (a.cos(), a.sin());
        let k_side = if c.abs() > 1e-6 { half_w / c.abs() } else { f32::INFINITY };
        let k_top = if sn > 1e-6 { h / sn } else { f32::INFINITY };
        let k = k_side.min(k_top);
        (k * c, k * sn)
    };
    for t in [-half_depth, half_depth] {
        let out = f.across * t.signum();
        for w in angles.windows(2) {
            let pts = [ring(w[0]), edge(w[0]), edge(w[1]), ring(w[1])].map(|(u, v)| f.p(s + u, y + v, t));
            b.polygon(&pts, out);
        }
    }
}

/// Newell's normal of a polygon outline (unit; robust for slightly non-planar quads).
pub fn newell(pts: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (i, a) in pts.iter().enumerate() {
        let b = pts[(i + 1) % pts.len()];
        n += Vec3::new((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    n.normalize()
}

/// UV in metres from a planar projection along the dominant axis of `n`; walls read with the
/// texture upright (v = −height) and not mirrored seen from the front.
pub fn planar_uv(p: Vec3, n: Vec3) -> Vec2 {
    let a = n.abs();
    if a.y >= a.x && a.y >= a.z {
        Vec2::new(p.x, p.z * n.y.signum())
    } else if a.x >= a.z {
        Vec2::new(-p.z * n.x.signum(), -p.y)
    } else {
        Vec2::new(p.x * n.z.signum(), -p.y)
    }
}
