//! The library's error type. Every variant names what failed (a file, and where known the line),
//! and says how to fix it: the binary prints these as they are.

use std::path::PathBuf;

/// Everything that can go wrong while loading a scene or rendering it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {path}: {source}. Check the path.")]
    Read {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },

    /// A scene file is not valid TOML, has an unknown key, a wrong type or a bad value.
    #[error("{}", at_position(path, *line, *column, message))]
    Scene {
        /// The scene file.
        path: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// What is wrong and how to fix it.
        message: String,
    },

    /// A mesh file could not be used.
    #[error("{path}: {message}")]
    Mesh {
        /// The mesh file (or the name of a mesh built in code).
        path: PathBuf,
        /// What is wrong and how to fix it.
        message: String,
    },

    /// An image file could not be decoded or used.
    #[error("{path}: {message}")]
    Image {
        /// The image file.
        path: PathBuf,
        /// What is wrong and how to fix it.
        message: String,
    },

    /// A glTF file could not be used. `pointer` is the JSON pointer of the culprit
    /// (`/meshes/0/primitives/1/attributes/POSITION`), empty for the whole file.
    #[error("{}", gltf_at(path, pointer, message))]
    Gltf {
        /// The .gltf or .glb file.
        path: PathBuf,
        /// The JSON pointer of what is wrong, or empty.
        pointer: String,
        /// What is wrong and how to fix it.
        message: String,
    },

    /// No usable EGL / OpenGL 3.3 core context could be made.
    #[error("no usable OpenGL 3.3 core context through EGL: {0}. On Debian/Ubuntu install Mesa's EGL and drivers: `apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri`.")]
    Platform(String),

    /// A shader failed to compile or link. Carries the driver's log.
    #[error("shader {name} failed to {stage}:\n{log}")]
    Shader {
        /// The shader file name, e.g. `lighting.frag`.
        name: String,
        /// `compile` or `link`.
        stage: &'static str,
        /// The driver's info log.
        log: String,
    },

    /// An OpenGL call failed (framebuffer incomplete, out of memory, ...).
    #[error("OpenGL: {0}")]
    Gl(String),

    /// A value passed in code is out of range.
    #[error("invalid {what}: {message}")]
    Invalid {
        /// What was invalid.
        what: &'static str,
        /// Why, and the accepted range.
        message: String,
    },

    /// An image differs from its golden reference beyond the thresholds, or the golden is missing.
    #[error("{path}: {message}")]
    Golden {
        /// The golden image.
        path: PathBuf,
        /// The statistics, the thresholds, and where the diff image was written.
        message: String,
    },

    /// An output file could not be written. The old file, if any, is left untouched.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The output file.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

/// `file:line:column: message`, or `file: message` for the whole file (line 0).
fn at_position(path: &std::path::Path, line: usize, column: usize, message: &str) -> String {
    match (line, column) {
        (0, _) => format!("{}: {message}", path.display()),
        (l, 0) => format!("{}:{l}: {message}", path.display()),
        (l, c) => format!("{}:{l}:{c}: {message}", path.display()),
    }
}

fn gltf_at(path: &std::path::Path, pointer: &str, message: &str) -> String {
    if pointer.is_empty() {
        format!("{}: {message}", path.display())
    } else {
        format!("{}: {pointer}: {message}", path.display())
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn mesh(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Mesh {
            path: path.into(),
            message: message.into(),
        }
    }

    pub(crate) fn image(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Image {
            path: path.into(),
            message: message.into(),
        }
    }

    pub(crate) fn gltf(
        path: impl Into<PathBuf>,
        pointer: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Gltf {
            path: path.into(),
            pointer: pointer.into(),
            message: message.into(),
        }
    }

    pub(crate) fn write(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::Write {
            path: path.into(),
            message: message.to_string(),
        }
    }
}
