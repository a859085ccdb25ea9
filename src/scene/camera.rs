//! The arc-ball camera: a target, two angles and a distance, and its projection.

use crate::error::Result;
use glam::{Mat4, Vec3};

/// An arc-ball camera: a target, two angles and a distance. θ is the azimuth from +X towards
/// +Z, φ the elevation; θ = 45°, φ = 35.264° looks along (−1, −1, −1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point looked at and orbited.
    pub target: Vec3,
    /// Azimuth in degrees.
    pub theta_deg: f32,
    /// Elevation in degrees, within ±90.
    pub phi_deg: f32,
    /// Distance from the target.
    pub distance: f32,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
    /// `Some(h)`: an orthographic camera whose view is `2h` world units high (glTF's `ymag` is
    /// `h`); the field of view is then unused. `None`: perspective.
    pub ortho_half_height: Option<f32>,
    /// The view's up direction (a glTF camera's own +Y, so its roll is kept). `None`: +Y, or
    /// +Z when looking straight up or down (the orbit camera's).
    pub up: Option<Vec3>,
}

impl Default for Camera {
    /// The original program's camera.
    fn default() -> Self {
        Camera {
            target: Vec3::ZERO,
            theta_deg: 45.0,
            phi_deg: 35.264,
            distance: 4.0,
            fov_y_deg: 35.0,
            near: 0.1,
            far: 100.0,
            ortho_half_height: None,
            up: None,
        }
    }
}

/// The unit vector at azimuth θ (from +X towards +Z) and elevation φ, in degrees.
pub fn direction(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(p.cos() * t.cos(), p.sin(), p.cos() * t.sin())
}

impl Camera {
    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * direction(self.theta_deg, self.phi_deg)
    }

    /// Sets the angles and distance so that the eye is at `eye`.
    pub fn set_eye(&mut self, eye: Vec3) {
        let d = eye - self.target;
        self.distance = d.length();
        if self.distance > 0.0 {
            self.phi_deg = (d.y / self.distance).clamp(-1.0, 1.0).asin().to_degrees();
            self.theta_deg = d.z.atan2(d.x).to_degrees();
        }
    }

    /// World → view matrix (right-handed, Y up).
    pub fn view(&self) -> Mat4 {
        let dir = direction(self.theta_deg, self.phi_deg);
        let up = match self.up {
            Some(up) if up.cross(dir).length_squared() > 1e-8 => up,
            _ if dir.y.abs() > 0.9999 => Vec3::Z,
            _ => Vec3::Y,
        };
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, up)
    }

    /// View → clip matrix (OpenGL depth range).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        if let Some(h) = self.ortho_half_height {
            return glam::camera::rh::proj::opengl::orthographic(
                -h * aspect,
                h * aspect,
                -h,
                h,
                self.near,
                self.far,
            );
        }
        glam::camera::rh::proj::opengl::perspective(
            self.fov_y_deg.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }

    /// Checks the camera can see anything: a finite target, |φ| ≤ 90, a distance > 0, a field
    /// of view in (0, 170) degrees and 0 < near < far, all finite.
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| {
            Err(crate::Error::Invalid {
                what: "camera",
                message,
            })
        };
        if !self.target.is_finite() || !self.theta_deg.is_finite() {
            return bad(format!(
                "target {} / theta {}: give finite values",
                self.target, self.theta_deg
            ));
        }
        if self.phi_deg.is_nan() || self.phi_deg.abs() > 90.0 {
            return bad(format!(
                "phi {}: the elevation is within ±90 degrees",
                self.phi_deg
            ));
        }
        if !(self.distance > 0.0 && self.distance.is_finite()) {
            return bad(format!(
                "distance {}: give a number > 0 (the eye is not at the target)",
                self.distance
            ));
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 170.0) {
            return bad(format!(
                "fov_y {}: give a field of view above 0 and below 170 degrees",
                self.fov_y_deg
            ));
        }
        if let Some(h) = self.ortho_half_height {
            if !(h > 0.0 && h.is_finite()) {
                return bad(format!(
                    "orthographic half height {h}: give a finite number > 0"
                ));
            }
        }
        if !(self.near > 0.0 && self.near < self.far && self.far.is_finite()) {
            return bad(format!(
                "near {} / far {}: give 0 < near < far, finite",
                self.near, self.far
            ));
        }
        Ok(())
    }

    /// The distance at which a sphere of `radius` around the target fills the view vertically.
    pub fn framing_distance(&self, radius: f32, aspect: f32) -> f32 {
        let half_y = self.fov_y_deg.to_radians() / 2.0;
        let half_x = (half_y.tan() * aspect).atan();
        radius / half_y.min(half_x).sin()
    }
}
