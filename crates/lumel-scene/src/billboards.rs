//! Billboards (the paper's figure 15): camera-facing quads showing a cycle of pre-generated
//! textures (a flipbook sprite sheet), drawn instanced, one draw call per set. Smoke and
//! explosions face the camera (spherical); trees turn about their trunk (cylindrical).
//!
//! The formulas here are the CPU references of `billboard.wgsl`.

use crate::ValidationError;
use glam::{Vec2, Vec3, Vec4};

/// How a billboard turns towards the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Orientation {
    /// The quad's normal points at the camera.
    Spherical,
    /// The quad's up stays on this (unit) axis; it turns about it towards the camera.
    Cylindrical(Vec3),
}

/// How a flipbook runs through its frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlayMode {
    /// 0, 1, …, n − 1, 0, 1, …
    Loop,
    /// 0, 1, …, n − 1, then the last frame.
    Once,
    /// 0, 1, …, n − 1, n − 2, …, 1, 0, 1, …
    PingPong,
}

impl PlayMode {
    /// The name files use (`ping-pong`).
    pub fn name(self) -> &'static str {
        match self {
            PlayMode::Loop => "loop",
            PlayMode::Once => "once",
            PlayMode::PingPong => "ping-pong",
        }
    }

    /// The mode [`PlayMode::name`] calls `s`.
    pub fn from_name(s: &str) -> Option<Self> {
        [PlayMode::Loop, PlayMode::Once, PlayMode::PingPong].into_iter().find(|m| m.name() == s)
    }
}

/// How a billboard's sheet is drawn over the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BillboardBlend {
    /// Opaque where the sheet's alpha ≥ the cutoff, discarded elsewhere (foliage).
    AlphaTest(f32),
    /// Straight alpha, drawn back to front.
    Alpha,
    /// Added to what is behind (fire, explosions).
    Additive,
    /// Premultiplied alpha (colour already × alpha in the sheet).
    Premultiplied,
}

impl BillboardBlend {
    /// The name files use (`alpha-test`).
    pub fn name(self) -> &'static str {
        match self {
            BillboardBlend::AlphaTest(_) => "alpha-test",
            BillboardBlend::Alpha => "alpha",
            BillboardBlend::Additive => "additive",
            BillboardBlend::Premultiplied => "premultiplied",
        }
    }
}

/// One billboard of a set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BillboardInstance {
    /// Centre of the quad's bottom edge (a tree's foot, a puff's base), world units.
    pub position: Vec3,
    /// Width and height, world units.
    pub size: Vec2,
    /// In-plane turn, radians (spherical only).
    pub rotation: f32,
    /// Time its flipbook starts, seconds.
    pub start: f32,
    /// Baked irradiance where it stands (lux, RGB), filled after the bake by
    /// `lumel_bake::light_billboards`; `None` until then.
    pub light: Option<Vec3>,
}

/// A set of billboards sharing a sprite sheet, orientation, timing and blending: one draw call.
#[derive(Clone, Debug, PartialEq)]
pub struct BillboardSet {
    /// The set's name.
    pub name: String,
    /// Index into [`crate::Scene::textures`] of the sprite sheet (sRGB colour, alpha).
    pub sheet: usize,
    /// Columns of the sheet's grid; frames run left to right, top to bottom.
    pub cols: u32,
    /// Rows of the sheet's grid.
    pub rows: u32,
    /// Frames used (1..=cols × rows).
    pub frames: u32,
    /// Frames a second.
    pub fps: f32,
    /// How the frames run.
    pub play: PlayMode,
    /// Cross-fade each frame into the next.
    pub blend_frames: bool,
    /// How the quads face the camera.
    pub orientation: Orientation,
    /// How the sheet is drawn over the scene.
    pub blend: BillboardBlend,
    /// Linear RGBA multiplier of the sheet.
    pub tint: Vec4,
    /// Lit: radiance = tint · sheet · E/π with E the baked light where it stands. Unlit: the
    /// sheet is emitted radiance, tint · sheet · `intensity` (cd/m²).
    pub lit: bool,
    /// Scale of an unlit sheet's radiance (cd/m² at sheet = tint = 1); unused when lit.
    pub intensity: f32,
    /// Fade out over this depth (world units) where the quad meets scene geometry; 0: hard.
    pub soft_distance: f32,
    /// Bake crossed cards of the sheet's first frame as alpha-tested shadow casters.
    pub cast_shadows: bool,
    /// The billboards of the set.
    pub instances: Vec<BillboardInstance>,
}

impl Default for BillboardSet {
    fn default() -> Self {
        Self {
            name: String::new(),
            sheet: 0,
            cols: 1,
            rows: 1,
            frames: 1,
            fps: 0.0,
            play: PlayMode::Loop,
            blend_frames: false,
            orientation: Orientation::Spherical,
            blend: BillboardBlend::Alpha,
            tint: Vec4::ONE,
            lit: true,
            intensity: 1.0,
            soft_distance: 0.0,
            cast_shadows: false,
            instances: Vec::new(),
        }
    }
}

/// The frame shown `t` seconds after the flipbook started, the next one and the weight of the
/// next (0 without frame blending): frame k runs over [k, k + 1) / fps.
pub fn flipbook_frame(t: f32, fps: f32, frames: u32, play: PlayMode) -> (u32, u32, f32) {
    let n = frames.max(1);
    let x = (t * fps).max(0.0);
    let f = x.floor();
    let (k, frac) = (f as u64, x - f);
    let at = |k: u64| -> u32 {
        match play {
            PlayMode::Loop => (k % n as u64) as u32,
            PlayMode::Once => k.min(n as u64 - 1) as u32,
            PlayMode::PingPong if n == 1 => 0,
            PlayMode::PingPong => {
                let period = 2 * (n as u64 - 1);
                let m = k % period;
                (if m < n as u64 { m } else { period - m }) as u32
            }
        }
    };
    (at(k), at(k + 1), frac)
}

/// The quad's (right, up, normal) for a billboard at `p` seen from `eye`.
pub fn billboard_basis(orientation: Orientation, p: Vec3, eye: Vec3, rotation: f32) -> (Vec3, Vec3, Vec3) {
    let to_eye = eye - p;
    match orientation {
        Orientation::Spherical => {
            let n = to_eye.normalize_or(Vec3::Z);
            let helper = if n.y.abs() > 0.999 { Vec3::Z } else { Vec3::Y };
            let right = helper.cross(n).normalize();
            let up = n.cross(right);
            let (s, c) = rotation.sin_cos();
            (right * c + up * s, up * c - right * s, n)
        }
        Orientation::Cylindrical(axis) => {
            let a = axis.normalize_or(Vec3::Y);
            let flat = to_eye - a * to_eye.dot(a);
            let n = flat.try_normalize().unwrap_or_else(|| a.any_orthonormal_vector());
            (a.cross(n), a, n)
        }
    }
}

/// UV rectangle (min, max) of frame `k` in a `cols` × `rows` sheet.
pub fn frame_rect(k: u32, cols: u32, rows: u32) -> (Vec2, Vec2) {
    let (cols, rows) = (cols.max(1), rows.max(1));
    let k = k % (cols * rows);
    let cell = Vec2::new(1.0 / cols as f32, 1.0 / rows as f32);
    let min = Vec2::new((k % cols) as f32, (k / cols) as f32) * cell;
    (min, min + cell)
}

impl BillboardSet {
    /// Why the set cannot be drawn, if it cannot.
    pub fn validate(&self, textures: usize) -> Result<(), ValidationError> {
        if self.sheet >= textures {
            return Err(format!("sheet texture {} does not exist ({textures} textures)", self.sheet).into());
        }
        if self.cols == 0 || self.rows == 0 || self.frames == 0 || self.frames > self.cols * self.rows {
            return Err(
                format!("{} frames do not fit a {}×{} sheet", self.frames, self.cols, self.rows).into()
            );
        }
        if !(self.fps.is_finite() && self.fps >= 0.0) {
            return Err(format!("fps {} is not a number ≥ 0", self.fps).into());
        }
        if let BillboardBlend::AlphaTest(c) = self.blend {
            if !(0.0..=1.0).contains(&c) {
                return Err(format!("alpha cutoff {c} is not in 0..=1").into());
            }
        }
        if let Some(i) = self.instances.iter().position(|b| {
            !(b.position.is_finite()
                && b.size.is_finite()
                && b.size.cmpgt(Vec2::ZERO).all()
                && b.start.is_finite())
        }) {
            return Err(format!("instance {i}: position, size (> 0) and start must be finite").into());
        }
        Ok(())
    }
}
