//! `pbr_gl.Camera`: a look-at or a calibrated (OpenCV) pinhole camera.

use crate::convert::{mat4_from_rows, rows_of, vec3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A camera: where it is, where it looks, and its projection. Make one with
/// `Camera.look_at`, `Camera.from_intrinsics` or `Camera.orbit`; a scene's own is
/// `scene.camera`.
#[pyclass(module = "pbr_gl", frozen)]
#[derive(Clone)]
pub struct Camera {
    pub inner: pbr_gl::Camera,
}

impl Camera {
    /// K for an image `width` x `height`, as a numpy array.
    pub fn intrinsics_array<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> Bound<'py, numpy::PyArray2<f64>> {
        let k = self.inner.intrinsics_for(width, height);
        let rows = vec![
            vec![k.fx as f64, 0.0, k.cx as f64],
            vec![0.0, k.fy as f64, k.cy as f64],
            vec![0.0, 0.0, 1.0],
        ];
        numpy::PyArray2::from_vec2(py, &rows).expect("3x3")
    }

    /// The camera-to-world pose (OpenCV axes), as a numpy array.
    pub fn pose_array<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let rows = rows_of(self.inner.camera_to_world());
        numpy::PyArray2::from_vec2(py, &rows.map(|r| r.to_vec())).expect("4x4")
    }
}

#[pymethods]
impl Camera {
    /// A perspective camera at `eye` looking at `target`, `up` giving the roll, with a
    /// vertical field of view of `yfov_deg` degrees.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up = [0.0, 1.0, 0.0], yfov_deg = 45.0, near = 0.05, far = 100.0))]
    fn look_at(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        yfov_deg: f64,
        near: f64,
        far: f64,
    ) -> PyResult<Self> {
        let (eye, target, up) = (vec3(eye), vec3(target), vec3(up));
        let d = target - eye;
        if d.length() <= 0.0 || !d.is_finite() {
            return Err(PyValueError::new_err(format!(
                "look_at: eye {eye} and target {target} must be finite and apart"
            )));
        }
        if up.cross(d).length_squared() <= 1e-12 * d.length_squared() * up.length_squared() {
            return Err(PyValueError::new_err(format!(
                "look_at: up {up} is parallel to the view direction {}; give another up",
                d.normalize()
            )));
        }
        let mut inner = pbr_gl::Camera {
            target,
            up: Some(up.normalize()),
            fov_y_deg: yfov_deg as f32,
            near: near as f32,
            far: far as f32,
            ..pbr_gl::Camera::default()
        };
        inner.set_eye(eye);
        inner.validate().map_err(crate::errors::to_py)?;
        Ok(Camera { inner })
    }

    /// A calibrated pinhole camera in OpenCV's convention: `K` the 3x3 intrinsics in pixels
    /// of a `width` x `height` image (pixel (0, 0)'s centre is the origin), `pose` the 4x4
    /// camera-to-world matrix (x right, y down, z forward). Render it at `width` x `height`.
    #[staticmethod]
    #[pyo3(signature = (K, width, height, pose, near = 0.05, far = 100.0))]
    #[allow(non_snake_case)]
    fn from_intrinsics(
        K: Vec<Vec<f64>>,
        width: u32,
        height: u32,
        pose: Vec<Vec<f64>>,
        near: f64,
        far: f64,
    ) -> PyResult<Self> {
        if K.len() != 3 || K.iter().any(|r| r.len() != 3) {
            return Err(PyValueError::new_err(
                "K: give the 3x3 intrinsics [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]",
            ));
        }
        if K[0][1] != 0.0 || K[1][0] != 0.0 || K[2] != [0.0, 0.0, 1.0] {
            return Err(PyValueError::new_err(format!(
                "K {K:?}: only [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew) is supported"
            )));
        }
        let pose = mat4_from_rows(&pose, "pose")?;
        let k = pbr_gl::scene::Intrinsics {
            fx: K[0][0] as f32,
            fy: K[1][1] as f32,
            cx: K[0][2] as f32,
            cy: K[1][2] as f32,
            width,
            height,
        };
        let rigid = pbr_gl::scene::is_rigid(&pose);
        if !rigid {
            return Err(PyValueError::new_err(
                "pose: give a rigid camera-to-world matrix (a rotation with determinant 1, a translation, last row 0 0 0 1)",
            ));
        }
        let mut inner = pbr_gl::Camera::from_intrinsics(k, pose);
        inner.near = near as f32;
        inner.far = far as f32;
        inner.validate().map_err(crate::errors::to_py)?;
        Ok(Camera { inner })
    }

    /// The arc-ball camera of the paper's program: `distance` from `target` at azimuth
    /// `theta_deg` (from +X towards +Z) and elevation `phi_deg`.
    #[staticmethod]
    #[pyo3(signature = (target = [0.0, 0.0, 0.0], theta_deg = 45.0, phi_deg = 35.264, distance = 4.0, yfov_deg = 35.0))]
    fn orbit(
        target: [f64; 3],
        theta_deg: f64,
        phi_deg: f64,
        distance: f64,
        yfov_deg: f64,
    ) -> PyResult<Self> {
        let inner = pbr_gl::Camera {
            target: vec3(target),
            theta_deg: theta_deg as f32,
            phi_deg: phi_deg as f32,
            distance: distance as f32,
            fov_y_deg: yfov_deg as f32,
            ..pbr_gl::Camera::default()
        };
        inner.validate().map_err(crate::errors::to_py)?;
        Ok(Camera { inner })
    }

    /// The eye position.
    #[getter]
    fn eye(&self) -> [f32; 3] {
        self.inner.eye().to_array()
    }

    /// The point looked at.
    #[getter]
    fn target(&self) -> [f32; 3] {
        self.inner.target.to_array()
    }

    /// The vertical field of view in degrees.
    #[getter]
    fn yfov_deg(&self) -> f32 {
        match self.inner.intrinsics {
            Some(k) => (2.0 * (k.height as f32 / (2.0 * k.fy)).atan()).to_degrees(),
            None => self.inner.fov_y_deg,
        }
    }

    /// The image size the intrinsics were given for, or None.
    #[getter]
    fn size(&self) -> Option<(u32, u32)> {
        self.inner.intrinsics.map(|k| (k.width, k.height))
    }

    /// The 4x4 camera-to-world pose in OpenCV's axes (x right, y down, z forward), as a
    /// numpy array.
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        self.pose_array(py)
    }

    /// The 4x4 world-to-camera matrix in OpenGL's axes (x right, y up, looking down -z).
    #[getter]
    fn view_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let rows = rows_of(self.inner.view());
        numpy::PyArray2::from_vec2(py, &rows.map(|r| r.to_vec())).expect("4x4")
    }

    /// The 3x3 intrinsics K (OpenCV) of this camera for an image `width` x `height`: its own
    /// if it was made from intrinsics, else those of its field of view.
    #[pyo3(signature = (width, height))]
    fn intrinsics<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> Bound<'py, numpy::PyArray2<f64>> {
        self.intrinsics_array(py, width, height)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        let e = c.eye();
        let t = c.target;
        match c.intrinsics {
            Some(k) => format!(
                "Camera.from_intrinsics(fx={}, fy={}, cx={}, cy={}, size={}x{}, eye=({}, {}, {}))",
                k.fx, k.fy, k.cx, k.cy, k.width, k.height, e.x, e.y, e.z
            ),
            None => format!(
                "Camera(eye=({}, {}, {}), target=({}, {}, {}), yfov_deg={})",
                e.x, e.y, e.z, t.x, t.y, t.z, c.fov_y_deg
            ),
        }
    }
}
