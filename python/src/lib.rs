//! pbr-gl from Python: the `pbr_gl._pbr_gl` extension module (re-exported by `pbr_gl`).
//!
//! A [`renderer::Renderer`] owns one thread with its own headless EGL context, so that GL
//! stays on the thread it was made on while Python calls it from any thread, with the GIL
//! released for the whole render. Scenes are shared with that thread copy-on-write, and the
//! thread keeps the last upload: a new camera costs no upload, an edit costs what it changed.

use pyo3::prelude::*;

mod camera;
mod convert;
mod errors;
mod output;
mod renderer;
mod scene;

/// The module: its classes and exceptions.
#[pymodule]
fn _pbr_gl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<renderer::Renderer>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<camera::Camera>()?;
    m.add_class::<output::Output>()?;
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("FileError", py.get_type::<errors::FileError>())?;
    m.add("DeviceError", py.get_type::<errors::DeviceError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
