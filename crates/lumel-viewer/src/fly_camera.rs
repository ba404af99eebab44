//! A free-flying camera for the viewer: yaw/pitch look, WASD/QE translation.

use glam::Vec3;
use lumel_scene::Camera;

/// A camera that flies: position and yaw/pitch, moved by [`MoveInput`].
#[derive(Clone, Debug)]
pub struct FlyCamera {
    /// Eye position (world, metres).
    pub position: Vec3,
    /// Radians about +Y; 0 looks down −Z.
    pub yaw: f32,
    /// Radians above the horizon, kept inside ±89°.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub yfov: f32,
    /// Near plane, metres.
    pub znear: f32,
    /// Far plane, metres.
    pub zfar: f32,
    /// Metres per second.
    pub speed: f32,
    /// Radians per pixel of mouse drag.
    pub sensitivity: f32,
}

/// Which movement keys are held.
#[derive(Clone, Copy, Debug, Default)]
pub struct MoveInput {
    /// W or ↑ held.
    pub forward: bool,
    /// S or ↓ held.
    pub back: bool,
    /// A or ← held.
    pub left: bool,
    /// D or → held.
    pub right: bool,
    /// E or Page Up held.
    pub up: bool,
    /// Q or Page Down held.
    pub down: bool,
    /// Shift held: four times as fast.
    pub fast: bool,
}

const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0;

impl FlyCamera {
    /// Takes over `cam`; `scene_size` (bounds diagonal, metres) sets the initial speed.
    pub fn from_camera(cam: &Camera, scene_size: f32) -> Self {
        let f = cam.forward.normalize_or(Vec3::NEG_Z);
        Self {
            position: cam.position,
            yaw: (-f.x).atan2(-f.z),
            pitch: f.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH),
            yfov: cam.yfov,
            znear: cam.znear,
            zfar: cam.zfar,
            speed: (scene_size * 0.25).max(0.1),
            sensitivity: 0.003,
        }
    }

    /// The unit view direction.
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(-sy * cp, sp, -cy * cp)
    }

    /// The scene camera of this view.
    pub fn camera(&self) -> Camera {
        Camera {
            name: "fly".into(),
            position: self.position,
            forward: self.forward(),
            up: Vec3::Y,
            yfov: self.yfov,
            znear: self.znear,
            zfar: self.zfar,
        }
    }

    /// Mouse drag by (dx, dy) pixels.
    pub fn look(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * self.sensitivity;
        self.pitch = (self.pitch - dy * self.sensitivity).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Scroll wheel: each step scales speed by 1.2.
    pub fn scroll(&mut self, steps: f32) {
        self.speed = (self.speed * 1.2f32.powf(steps)).clamp(1e-3, 1e5);
    }

    /// Moves by the held keys for `dt` seconds: W/S along the view, A/D sideways, E/Q along ±Y.
    pub fn update(&mut self, input: &MoveInput, dt: f32) {
        let f = self.forward();
        let right = f.cross(Vec3::Y).normalize_or(Vec3::X);
        let axis = |pos: bool, neg: bool| pos as i32 as f32 - neg as i32 as f32;
        let dir = f * axis(input.forward, input.back)
            + right * axis(input.right, input.left)
            + Vec3::Y * axis(input.up, input.down);
        let speed = if input.fast { self.speed * 4.0 } else { self.speed };
        self.position += dir.normalize_or_zero() * speed * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_a_camera_direction() {
        let cam = Camera::look_at("c", Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.5, -1.0), 0.8);
        let fly = FlyCamera::from_camera(&cam, 10.0);
        assert!(fly.forward().distance(cam.forward) < 1e-5);
    }
}
