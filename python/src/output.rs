//! `pbr_gl.Output`: one render's arrays (colour, HDR, depth, normals, ids) and its camera.

use numpy::PyArrayMethods;
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What a render returns: the outputs asked for, as numpy arrays of the image's shape
/// (rows top-down), and the camera's intrinsics and pose for the image.
#[pyclass(module = "pbr_gl", frozen)]
pub struct Output {
    pub width: u32,
    pub height: u32,
    pub color: Option<Py<PyAny>>,
    pub hdr: Option<Py<PyAny>>,
    pub depth: Option<Py<PyAny>>,
    pub normal: Option<Py<PyAny>>,
    pub ids: Option<Py<PyAny>>,
    pub id_table: Py<PyDict>,
    pub intrinsics: Py<PyAny>,
    pub pose: Py<PyAny>,
}

fn asked(a: &Option<Py<PyAny>>, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
    match a {
        Some(a) => Ok(a.clone_ref(py)),
        None => Err(PyAttributeError::new_err(format!(
            "{name} was not rendered: ask for it with outputs=(..., \"{name}\")"
        ))),
    }
}

#[pymethods]
impl Output {
    /// (H, W, 4) uint8: the final image, sRGB-encoded, alpha 255.
    #[getter]
    fn color(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        asked(&self.color, py, "color")
    }

    /// (H, W, 3) float32: linear radiance before tone mapping (the luminance buffer).
    #[getter]
    fn hdr(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        asked(&self.hdr, py, "hdr")
    }

    /// (H, W) float32: depth along the camera's view axis (a pinhole camera's z), in scene
    /// units (metres for glTF); with `depth="ray"`, the distance from the eye. inf where empty.
    #[getter]
    fn depth(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        asked(&self.depth, py, "depth")
    }

    /// (H, W, 3) float32: unit normals (normal maps applied, facing the camera), in world
    /// space, or camera space (OpenCV axes) with `normal_space="camera"`; zero where empty.
    #[getter]
    fn normal(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        asked(&self.normal, py, "normal")
    }

    /// (H, W) uint32: the object's index in the scene + 1 (a glTF file: one object per node
    /// and primitive, in `id_table`), 0 = background. Exact at every pixel: one sample at its
    /// centre, whatever the antialiasing.
    #[getter]
    fn ids(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        asked(&self.ids, py, "ids")
    }

    /// {id: object name} for every object of the scene (0, the background, is not in it).
    #[getter]
    fn id_table(&self, py: Python<'_>) -> Py<PyDict> {
        self.id_table.clone_ref(py)
    }

    /// The 3x3 intrinsics K (OpenCV) of the image.
    #[getter]
    #[allow(non_snake_case)]
    fn K(&self, py: Python<'_>) -> Py<PyAny> {
        self.intrinsics.clone_ref(py)
    }

    /// The 4x4 camera-to-world pose (OpenCV axes: x right, y down, z forward).
    #[getter]
    fn pose(&self, py: Python<'_>) -> Py<PyAny> {
        self.pose.clone_ref(py)
    }

    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.height
    }

    /// The colour image as PNG bytes (Jupyter shows an `Output` as its image).
    fn _repr_png_(&self, py: Python<'_>) -> PyResult<Option<Vec<u8>>> {
        let Some(color) = &self.color else {
            return Ok(None);
        };
        let array = color.bind(py).cast::<numpy::PyArray3<u8>>()?.readonly();
        let pixels = array.as_slice()?.to_vec();
        let img = image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| PyAttributeError::new_err("color: not an (H, W, 4) image"))?;
        pbr_gl::output::encode_png(std::path::Path::new("output.png"), &img)
            .map(Some)
            .map_err(crate::errors::to_py)
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = [
            ("color", &self.color),
            ("hdr", &self.hdr),
            ("depth", &self.depth),
            ("normal", &self.normal),
            ("ids", &self.ids),
        ]
        .iter()
        .filter(|(_, a)| a.is_some())
        .map(|(n, _)| *n)
        .collect();
        format!(
            "Output({}x{}, outputs=({}))",
            self.width,
            self.height,
            names.join(", ")
        )
    }
}
