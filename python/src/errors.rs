//! pbr-gl's errors as Python exceptions, carrying the library's message (which names the
//! file, the line where known, and the fix).

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(
    _pbr_gl,
    Error,
    PyException,
    "Something pbr-gl could not do; the message says what, where and how to fix it."
);
create_exception!(
    _pbr_gl,
    FileError,
    Error,
    "An input file (scene, mesh, image, glTF, environment) could not be read or used."
);
create_exception!(
    _pbr_gl,
    DeviceError,
    Error,
    "No usable OpenGL 3.3 context through EGL, or the GL device failed (driver, shader, memory)."
);

/// The Python exception for a library error: `FileError` for what came from a file,
/// `DeviceError` for the GL side, `ValueError` for a value given in code, else `Error`.
pub fn to_py(e: pbr_gl::Error) -> PyErr {
    use pbr_gl::Error as E;
    let message = e.to_string();
    match e {
        E::Read { .. } | E::Scene { .. } | E::Mesh { .. } | E::Image { .. } | E::Gltf { .. } => {
            FileError::new_err(message)
        }
        E::Platform(_) | E::Shader { .. } | E::Gl(_) => DeviceError::new_err(message),
        E::Invalid { .. } => pyo3::exceptions::PyValueError::new_err(message),
        _ => Error::new_err(message),
    }
}

/// `?` on a library result inside a Python method.
pub trait OrPy<T> {
    /// The result with its error as a Python exception.
    fn or_py(self) -> pyo3::PyResult<T>;
}

impl<T> OrPy<T> for pbr_gl::Result<T> {
    fn or_py(self) -> pyo3::PyResult<T> {
        self.map_err(to_py)
    }
}
