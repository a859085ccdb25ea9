//! The paper's frame, one module per pass. Each pass owns its shader program and its targets;
//! [`frame`] alone knows their order:
//!
//! 1. [`gbuffer`] — objects → two RGBA32F layers + depth, each object's index in the stencil.
//! 2. [`lighting`] — ambient once, then per light: [`shadow`] pass into the one shadow map, and a
//!    fullscreen Cook-Torrance pass per object (stencil-tested), added ONE/ONE into the RGBA32F
//!    luminance buffer.
//! 3. [`tonemap`] — luminance → 8-bit, exponential tone mapping and gamma.

mod frame;
pub mod gbuffer;
mod gpu_scene;
pub mod inspect;
mod legend;
pub mod lighting;
pub mod shadow;
pub mod tonemap;

pub use frame::{luminance_range, Frame, Inspected, PassTimes, Renderer, View};
pub use gpu_scene::{GpuObject, GpuScene};
pub use inspect::Inspect;

use crate::gl::ShaderSource;

/// At most this many objects in a scene: each is tagged by an 8-bit stencil value (0 = background).
pub const MAX_OBJECTS: usize = 255;

/// The GLSL sources of every pass: built into the binary (so it runs from any folder), or
/// read from a folder (`pbr-gl view --watch-shaders` reloads them while it runs).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaders {
    files: Vec<ShaderSource>,
}

macro_rules! builtin {
    ($($name:literal),* $(,)?) => {
        vec![$(ShaderSource {
            name: $name,
            text: std::borrow::Cow::Borrowed(include_str!(concat!("../../shaders/", $name))),
        }),*]
    };
}

impl Shaders {
    /// Files that other files `#include`.
    pub const LIBRARY: [&'static str; 3] = ["brdf.glsl", "material.glsl", "lights.glsl"];

    /// The sources compiled into the binary.
    pub fn builtin() -> Self {
        Shaders {
            files: builtin![
                "brdf.glsl",
                "material.glsl",
                "lights.glsl",
                "fullscreen.vert",
                "gbuffer.vert",
                "gbuffer.frag",
                "shadow.vert",
                "shadow.frag",
                "shadow_cube.frag",
                "ambient.frag",
                "lighting.frag",
                "floor.frag",
                "lighting_loop.frag",
                "inspect.frag",
                "tonemap.frag",
            ],
        }
    }

    /// The same files read from `dir` (e.g. the checkout's `shaders/`).
    pub fn load_dir(dir: &std::path::Path) -> crate::Result<Self> {
        let mut files = Vec::new();
        for f in Self::builtin().files {
            let path = dir.join(f.name);
            let text = std::fs::read_to_string(&path)
                .map_err(|source| crate::Error::Read { path, source })?;
            files.push(ShaderSource {
                name: f.name,
                text: text.into(),
            });
        }
        Ok(Shaders { files })
    }

    /// The file names, for watching.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.files.iter().map(|f| f.name)
    }

    fn get(&self, name: &str) -> &ShaderSource {
        self.files
            .iter()
            .find(|f| f.name == name)
            .expect("a known shader file")
    }

    /// Compiles and links `vertex` + `fragment` (file names), with the library for `#include`.
    pub fn program(
        &self,
        gl: &crate::gl::Gl,
        vertex: &str,
        fragment: &str,
    ) -> crate::Result<crate::gl::Program> {
        self.program_with(gl, vertex, fragment, &[])
    }

    /// As [`Shaders::program`], with `#define NAME VALUE` lines (`"NAME VALUE"`) put into the
    /// fragment shader right after its `#version` line (line numbers in errors stay true).
    pub fn program_with(
        &self,
        gl: &crate::gl::Gl,
        vertex: &str,
        fragment: &str,
        defines: &[&str],
    ) -> crate::Result<crate::gl::Program> {
        let frag = self.get(fragment);
        let frag = if defines.is_empty() {
            frag.clone()
        } else {
            let (first, rest) = frag.text.split_once('\n').unwrap_or((&frag.text, ""));
            let mut text = format!("{first}\n");
            for d in defines {
                text.push_str(&format!("#define {d}\n"));
            }
            text.push_str(&format!("#line 2 0\n{rest}"));
            ShaderSource {
                name: frag.name,
                text: text.into(),
            }
        };
        let library: Vec<ShaderSource> =
            Self::LIBRARY.iter().map(|n| self.get(n).clone()).collect();
        crate::gl::Program::new(gl, self.get(vertex), &frag, &library)
    }
}
