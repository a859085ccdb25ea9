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
    /// A calibrated pinhole camera's intrinsics (OpenCV's K): then the projection is K's
    /// (off-centre principal point, fx ≠ fy), and the field of view and aspect are unused.
    pub intrinsics: Option<Intrinsics>,
}

/// A pinhole camera's intrinsics in OpenCV's convention, in pixels of an image `width` x
/// `height`: a point (X, Y, Z) in the camera's frame (x right, y down, z forward) is seen at
/// pixel u = fx·X/Z + cx, v = fy·Y/Z + cy, where (0, 0) is the centre of the top-left pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Focal length in pixels, horizontally.
    pub fx: f32,
    /// Focal length in pixels, vertically.
    pub fy: f32,
    /// Principal point, horizontally (pixels from the top-left pixel's centre).
    pub cx: f32,
    /// Principal point, vertically.
    pub cy: f32,
    /// The image width these are for.
    pub width: u32,
    /// The image height these are for.
    pub height: u32,
}

/// Whether `m` is a rigid camera-to-world matrix, as a pose must be: a rotation (orthonormal,
/// determinant 1, within 1e-3) and a translation, last row 0 0 0 1, all finite.
pub fn is_rigid(m: &Mat4) -> bool {
    let r = glam::Mat3::from_mat4(*m);
    m.is_finite()
        && m.row(3) == glam::Vec4::W
        && (r.transpose() * r).abs_diff_eq(glam::Mat3::IDENTITY, 1e-3)
        && r.determinant() > 0.0
}

/// OpenCV's camera frame (y down, z forward) to OpenGL's (y up, looking down −z), and back.
const OPENCV_TO_GL: Mat4 = Mat4::from_cols_array(&[
    1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
]);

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
            intrinsics: None,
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

    /// A calibrated camera: intrinsics `k` and the pose as OpenCV gives it, camera-to-world
    /// (x right, y down, z forward), with the default near and far planes. Render it at
    /// `k.width` x `k.height` for the pixels to line up with the calibration's.
    pub fn from_intrinsics(k: Intrinsics, camera_to_world: Mat4) -> Self {
        let eye = camera_to_world.transform_point3(Vec3::ZERO);
        let forward = camera_to_world.transform_vector3(Vec3::Z).normalize();
        let up = -camera_to_world.transform_vector3(Vec3::Y).normalize();
        let mut camera = Camera {
            target: eye + forward,
            up: Some(up),
            intrinsics: Some(k),
            fov_y_deg: (2.0 * (k.height as f32 / (2.0 * k.fy)).atan()).to_degrees(),
            ..Camera::default()
        };
        camera.set_eye(eye);
        camera
    }

    /// The pose in OpenCV's convention: camera-to-world, x right, y down, z forward.
    pub fn camera_to_world(&self) -> Mat4 {
        (OPENCV_TO_GL * self.view()).inverse()
    }

    /// The intrinsics of this camera for an image `width` x `height`: its own, or those of
    /// its field of view (square pixels, the principal point at the image's centre).
    pub fn intrinsics_for(&self, width: u32, height: u32) -> Intrinsics {
        if let Some(k) = self.intrinsics {
            return k;
        }
        let f = height as f32 / 2.0 / (self.fov_y_deg.to_radians() / 2.0).tan();
        Intrinsics {
            fx: f,
            fy: f,
            cx: width as f32 / 2.0 - 0.5,
            cy: height as f32 / 2.0 - 0.5,
            width,
            height,
        }
    }

    /// View → clip matrix (OpenGL depth range).
    pub fn projection(&self, aspect: f32) -> Mat4 {
        if let Some(k) = self.intrinsics {
            return off_axis(&k, self.near, self.far);
        }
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
    /// of view in (0, 170) degrees and 0 < near < far, all finite; intrinsics with focal
    /// lengths > 0, a finite principal point and an image size.
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| {
            Err(crate::Error::Invalid {
                what: "camera",
                message,
            })
        };
        if let Some(k) = self.intrinsics {
            let focal = |f: f32| f > 0.0 && f.is_finite();
            if !(focal(k.fx) && focal(k.fy) && k.cx.is_finite() && k.cy.is_finite())
                || k.width == 0
                || k.height == 0
            {
                return bad(format!(
                    "intrinsics {k:?}: give fx, fy > 0, a finite principal point and the image size"
                ));
            }
        }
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

/// The projection of intrinsics `k` (OpenCV's pixel convention) into OpenGL's clip space, with
/// the depth range of near and far.
fn off_axis(k: &Intrinsics, near: f32, far: f32) -> Mat4 {
    let (w, h) = (k.width as f32, k.height as f32);
    // x_ndc = 2 (u + ½) / W − 1 and y_ndc = 1 − 2 (v + ½) / H, with u = fx·x/(−z) + cx and
    // v = fy·(−y)/(−z) + cy in OpenGL's view space (y up, looking down −z).
    let mut m = Mat4::ZERO;
    m.x_axis.x = 2.0 * k.fx / w;
    m.y_axis.y = 2.0 * k.fy / h;
    m.z_axis.x = 1.0 - 2.0 * (k.cx + 0.5) / w;
    m.z_axis.y = 2.0 * (k.cy + 0.5) / h - 1.0;
    m.z_axis.z = -(far + near) / (far - near);
    m.z_axis.w = -1.0;
    m.w_axis.z = -2.0 * far * near / (far - near);
    m
}
