//! An orbit camera for the viewer: drag turns about a target, scroll and W/S dolly, A/D and
//! Q/E turn and raise it by keys.

use crate::fly_camera::{FlyCamera, MoveInput};
use glam::Vec3;
use lumel_scene::Camera;

const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0;

/// A camera that turns about a target point.
#[derive(Clone, Debug)]
pub struct OrbitCamera {
    /// The point looked at and turned about (world, metres).
    pub target: Vec3,
    /// Metres from the target.
    pub distance: f32,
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
    /// Radians per pixel of drag.
    pub sensitivity: f32,
}

impl OrbitCamera {
    /// Looks where `fly` looks, about the point `distance` ahead of it.
    pub fn from_fly(fly: &FlyCamera, distance: f32) -> Self {
        let distance = distance.max(1e-3);
        Self {
            target: fly.position + fly.forward() * distance,
            distance,
            yaw: fly.yaw,
            pitch: fly.pitch,
            yfov: fly.yfov,
            znear: fly.znear,
            zfar: fly.zfar,
            sensitivity: fly.sensitivity,
        }
    }

    /// The unit view direction (eye → target).
    pub fn forward(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(-sy * cp, sp, -cy * cp)
    }

    /// The eye: `distance` behind the target.
    pub fn position(&self) -> Vec3 {
        self.target - self.forward() * self.distance
    }

    /// The scene camera of this view.
    pub fn camera(&self) -> Camera {
        Camera {
            name: "orbit".into(),
            position: self.position(),
            forward: self.forward(),
            up: Vec3::Y,
            yfov: self.yfov,
            znear: self.znear,
            zfar: self.zfar,
        }
    }

    /// Mouse drag by (dx, dy) pixels: the eye turns about the target.
    pub fn look(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx * self.sensitivity;
        self.pitch = (self.pitch - dy * self.sensitivity).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Scroll wheel: each step up brings the eye 1/1.2 closer.
    pub fn scroll(&mut self, steps: f32) {
        self.distance = (self.distance / 1.2f32.powf(steps)).clamp(1e-3, 1e5);
    }

    /// Keys: W/S dolly, A/D turn, E/Q raise and lower the eye (Shift faster).
    pub fn update(&mut self, input: &MoveInput, dt: f32) {
        let axis = |pos: bool, neg: bool| pos as i32 as f32 - neg as i32 as f32;
        let rate = if input.fast { 4.0 } else { 1.0 } * dt;
        self.distance = (self.distance * (-axis(input.forward, input.back) * rate).exp()).clamp(1e-3, 1e5);
        self.yaw += axis(input.left, input.right) * rate;
        self.pitch = (self.pitch - axis(input.up, input.down) * rate).clamp(-MAX_PITCH, MAX_PITCH);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orbit_keeps_the_target_and_distance() {
        let cam = Camera::look_at("c", Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, 1.0, 0.0), 0.8);
        let mut orbit = OrbitCamera::from_fly(&FlyCamera::from_camera(&cam, 10.0), 5.0);
        assert!(orbit.target.distance(Vec3::new(0.0, 1.0, 0.0)) < 1e-4);
        assert!(orbit.position().distance(cam.position) < 1e-4);
        orbit.look(300.0, -120.0);
        assert!((orbit.position().distance(orbit.target) - 5.0).abs() < 1e-4);
        let c = orbit.camera();
        let to_target = (orbit.target - c.position).normalize();
        assert!(to_target.dot(c.forward) > 0.9999, "still looks at the target");
        orbit.scroll(1.0);
        assert!((orbit.distance - 5.0 / 1.2).abs() < 1e-4);
    }
}
