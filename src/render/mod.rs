//! The paper's frame, one module per pass. Each pass owns its targets and declares, once, in
//! its [`PassInfo`], the programs it draws with, the teaching views it offers and the name its
//! time is reported under; [`frame`] alone knows their order:
//!
//! 1. [`gbuffer`] — objects → two RGBA32F layers + depth, each object's index in the stencil.
//! 2. [`ssao`] — (optional) screen-space ambient occlusion from the G-buffer.
//! 3. [`ambient`] — the luminance buffer cleared to the ambient colour, `ambient · albedo · ao`
//!    on every object's pixels.
//!    [`environment`] — (optional) light from an environment map, added, and its background.
//! 4. per light: [`shadow`] pass into the one shadow map, then [`lighting`]: a fullscreen
//!    Cook-Torrance pass per object (stencil-tested), added ONE/ONE into the RGBA32F luminance
//!    buffer.
//! 5. [`emissive`] — emitting (glTF) objects drawn again, their emitted light added.
//! 6. [`tonemap`] — luminance → 8-bit, exponential tone mapping and gamma (averaging the
//!    samples of a supersampled frame).
//! 7. [`fxaa`] — (optional) FXAA on the 8-bit image.
//!
//! [`inspect`] draws the teaching views. Adding a pass: `docs/adding-a-pass.md`.

mod frame;
mod gpu_scene;
pub(crate) mod legend;
mod textures;
mod views;

pub use frame::{luminance_range, Frame, Inspected, PassTimes, Renderer, View};
pub use gpu_scene::{GpuObject, GpuScene};
pub use views::{
    dump as dump_views, encode_all as encode_views, render_all as render_all_views,
    write_frame_outputs, Inspect, RenderedView, Show, ViewDesc,
};

use crate::error::{Error, Result};
use crate::gl::{Gl, Program, ShaderSource, Texture};
use std::collections::HashMap;

/// A program a pass draws with: its name (unique in the renderer), its vertex and fragment
/// files under `shaders/`, and `#define`s (`"NAME VALUE"`) put into both.
#[derive(Clone, Copy, Debug)]
pub struct ProgramDesc {
    /// Name, e.g. `"ssao_blur"`: how the pass finds it in [`Programs`].
    pub name: &'static str,
    /// Vertex shader file.
    pub vertex: &'static str,
    /// Fragment shader file.
    pub fragment: &'static str,
    /// `#define` lines.
    pub defines: &'static [&'static str],
}

impl ProgramDesc {
    /// A fullscreen program: `fullscreen.vert` and `fragment`.
    pub const fn fullscreen(name: &'static str, fragment: &'static str) -> Self {
        ProgramDesc {
            name,
            vertex: "fullscreen.vert",
            fragment,
            defines: &[],
        }
    }

    /// As [`ProgramDesc::fullscreen`], compiled with `defines`.
    pub const fn fullscreen_with(
        name: &'static str,
        fragment: &'static str,
        defines: &'static [&'static str],
    ) -> Self {
        ProgramDesc {
            name,
            vertex: "fullscreen.vert",
            fragment,
            defines,
        }
    }
}

/// What a pass declares about itself, once: everything else (the shader programs compiled and
/// reloaded, the frame's timing slots, the bench's columns, the teaching views and their keys)
/// derives from the list of these, [`PASSES`].
#[derive(Debug)]
pub struct PassInfo {
    /// Short name: the timing slot in [`PassTimes`] and the bench's column.
    pub name: &'static str,
    /// One line on what it does.
    pub about: &'static str,
    /// Whether its time is part of a frame's (the teaching views' pass is not).
    pub timed: bool,
    /// Its programs.
    pub programs: &'static [ProgramDesc],
    /// Its teaching views.
    pub views: &'static [ViewDesc],
}

/// A pass: made once per renderer; draws with programs looked up by name in [`Programs`].
pub trait Pass: Sized {
    /// What the pass declares about itself.
    const INFO: PassInfo;
    /// Makes the pass (its targets may be made later, at the frame's size).
    fn new(gl: &Gl) -> Result<Self>;
    /// The texture it calls `name`, if it made one this frame (for the teaching views).
    fn output(&self, _name: &str) -> Option<&Texture> {
        None
    }
}

/// Declares the passes: a module, a field of [`Passes`] and an entry of [`PASSES`] each, for
/// the passes of a frame (in its order), then the teaching views' pass (which the renderer
/// keeps apart: it reads the others' outputs while it draws).
macro_rules! passes {
    (frame: [$($module:ident :: $ty:ident),* $(,)?], views: $vmodule:ident :: $vty:ident $(,)?) => {
        $(pub mod $module;)*
        pub mod $vmodule;

        /// Every pass of a frame, one field each.
        pub struct Passes {
            $(
                #[doc = concat!("The `", stringify!($module), "` pass.")]
                pub $module: $module::$ty,
            )*
        }

        impl Passes {
            fn new(gl: &Gl) -> Result<Self> {
                Ok(Passes { $($module: $module::$ty::new(gl)?,)* })
            }

            /// The texture a pass calls `name`, from whichever pass made it this frame.
            pub fn output(&self, name: &str) -> Option<&Texture> {
                None$(.or_else(|| self.$module.output(name)))*
            }
        }

        /// Every pass's declaration, in the order of a frame, then the views' pass.
        pub const PASSES: &[&PassInfo] =
            &[$(&<$module::$ty as Pass>::INFO,)* &<$vmodule::$vty as Pass>::INFO];
    };
}

passes! {
    frame: [
        gbuffer::GBufferPass,
        ssao::SsaoPass,
        ambient::AmbientPass,
        environment::EnvironmentPass,
        shadow::ShadowPass,
        lighting::LightingPass,
        emissive::EmissivePass,
        tonemap::TonemapPass,
        fxaa::FxaaPass,
    ],
    views: inspect::InspectPass,
}

/// The GLSL sources: built into the binary (every file of `shaders/`, so it runs from any
/// folder), or read from a folder (`pbr-gl view --watch-shaders` reloads them while it runs).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaders {
    files: Vec<ShaderSource>,
}

/// Every file under `shaders/`, listed by `build.rs`.
const BUILTIN: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

impl Shaders {
    /// The sources compiled into the binary.
    pub fn builtin() -> Self {
        Shaders {
            files: BUILTIN
                .iter()
                .map(|(name, text)| ShaderSource {
                    name,
                    text: std::borrow::Cow::Borrowed(text),
                })
                .collect(),
        }
    }

    /// The same files read from `dir` (e.g. the checkout's `shaders/`).
    pub fn load_dir(dir: &std::path::Path) -> Result<Self> {
        let mut files = Vec::new();
        for f in Self::builtin().files {
            let path = dir.join(f.name);
            let bytes =
                crate::input::read_limited(&path, 1 << 20, "a shader").map_err(|source| {
                    Error::Read {
                        path: path.clone(),
                        source,
                    }
                })?;
            let text = String::from_utf8(bytes).map_err(|_| Error::Shader {
                name: f.name.to_string(),
                stage: "read",
                log: format!("{} is not UTF-8 text", path.display()),
            })?;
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

    fn get(&self, name: &str) -> Result<&ShaderSource> {
        self.files
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| Error::Shader {
                name: name.to_string(),
                stage: "find",
                log: format!("no file {name:?} under shaders/"),
            })
    }

    /// The files that others `#include` (`*.glsl`).
    fn library(&self) -> Vec<ShaderSource> {
        self.files
            .iter()
            .filter(|f| f.name.ends_with(".glsl"))
            .cloned()
            .collect()
    }

    /// Compiles and links one program.
    pub fn program(&self, gl: &Gl, desc: &ProgramDesc) -> Result<Program> {
        Program::new(
            gl,
            self.get(desc.vertex)?,
            self.get(desc.fragment)?,
            &self.library(),
            desc.defines,
        )
    }
}

/// Every program of every pass, by name, compiled when first needed. A plain frame draws with 8
/// of them (`tests/startup.rs`): SSAO, the environment, FXAA, the teaching views, the bench's
/// floor and the other shading and tone-map variants wait until used, where linking them all
/// at start-up cost llvmpipe about 0.2 s without a shader cache (docs/performance.md).
/// [`Programs::compile`] compiles all; a shader reload ([`Programs::recompile`]) too, to report
/// an error in any file.
pub struct Programs {
    gl: Gl,
    shaders: Shaders,
    map: HashMap<&'static str, (&'static ProgramDesc, std::cell::OnceCell<Program>)>,
}

impl Programs {
    /// Knows every program that [`PASSES`] declare and compiles none yet: each is compiled by
    /// [`Programs::prepare`].
    pub fn lazy(gl: &Gl, shaders: &Shaders) -> Self {
        let map = PASSES
            .iter()
            .flat_map(|info| info.programs)
            .map(|desc| (desc.name, (desc, std::cell::OnceCell::new())))
            .collect();
        Programs {
            gl: gl.clone(),
            shaders: shaders.clone(),
            map,
        }
    }

    /// Compiles every program that [`PASSES`] declare. On an error (with the file and line)
    /// nothing is returned: shader reloading keeps the last good set.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Self> {
        let programs = Self::lazy(gl, shaders);
        let names: Vec<&str> = programs.map.keys().copied().collect();
        programs.prepare(&names)?;
        Ok(programs)
    }

    /// As [`Programs::compile`] (every program, so that an error in any file is reported), then
    /// keeps only those that `previous` had compiled: shader reloading leaves the number of
    /// live programs as it was (the viewer's soak counts GL objects).
    pub fn recompile(gl: &Gl, shaders: &Shaders, previous: &Programs) -> Result<Self> {
        let mut programs = Self::compile(gl, shaders)?;
        for (name, (_, cell)) in programs.map.iter_mut() {
            let used = previous
                .map
                .get(name)
                .is_some_and(|(_, c)| c.get().is_some());
            if !used {
                cell.take();
            }
        }
        Ok(programs)
    }

    /// Compiles those of `names` not compiled yet (unknown names are ignored).
    pub fn prepare(&self, names: &[&str]) -> Result<()> {
        for name in names {
            let Some((desc, cell)) = self.map.get(name) else {
                continue;
            };
            if cell.get().is_none() {
                let start = std::time::Instant::now();
                let program = self.shaders.program(&self.gl, desc)?;
                crate::gl::check_error(&self.gl, "compiling the shader programs")?;
                log::trace!(
                    "program {} compiled and linked in {:.1} ms",
                    desc.name,
                    start.elapsed().as_secs_f64() * 1e3
                );
                let _ = cell.set(program);
            }
        }
        Ok(())
    }

    /// How many are compiled.
    pub fn compiled(&self) -> usize {
        self.map.values().filter(|(_, c)| c.get().is_some()).count()
    }

    /// How many the passes declare.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// Whether the passes declare none.
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// The program called `name`, as a pass declared it, compiled now if no frame has used it
    /// yet. A frame prepares the programs it is known to draw first (`frame.rs`), so that a
    /// driver's failure to compile them is returned as an error; any other program — a new
    /// pass's, say — is compiled here, at its first use, from sources that compiled before
    /// (the built-in ones, which the tests compile, or a reload's, all compiled by
    /// [`Programs::recompile`]).
    ///
    /// # Panics
    /// If no pass declares `name` (a pass asked for a program it did not list in its
    /// [`PassInfo`]: a bug the test suite's frames find), or if a program that compiled
    /// before fails to compile now (the driver out of memory).
    pub fn get(&self, name: &str) -> &Program {
        let (desc, cell) = self
            .map
            .get(name)
            .unwrap_or_else(|| panic!("no pass declares a program named {name:?}"));
        cell.get_or_init(|| {
            self.shaders
                .program(&self.gl, desc)
                .unwrap_or_else(|e| panic!("program {name:?} no longer compiles: {e}"))
        })
    }
}
