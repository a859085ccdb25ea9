//! The paper's frame, one module per pass. Each pass owns its targets and declares, once, in
//! its [`PassInfo`], the programs it draws with, the teaching views it offers and the name its
//! time is reported under; `frame` alone knows their order:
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
//!
//! Then the post chain, each pass taking the image before it: [`bloom`] — (optional) the
//! frame mixed with its glow, in HDR; [`tonemap`] — luminance → 8-bit, exponential tone
//! mapping and gamma (averaging the samples of a supersampled frame); [`fxaa`] — (optional)
//! FXAA on the 8-bit image.
//!
//! [`inspect`] draws the teaching views; [`data`] the depth, normals and ids when asked for.
//! What passes share is in [`shared`]; they never import each other. Adding a pass:
//! `docs/adding-a-pass.md`.

mod env_maps;
mod frame;
mod gpu_scene;
pub(crate) mod legend;
mod programs;
pub mod shared;
mod textures;
mod views;

pub use frame::{luminance_range, Frame, Inspected, PassTimes, Renderer, View, FORWARD_LIGHTS};
pub use gpu_scene::{GpuEnvironment, GpuObject, GpuScene};
pub use views::{render_all as render_all_views, Inspect, RenderedView, Show, ViewDesc};

pub use programs::{Define, ProgramKey, Programs, Shader, Shaders, WITH_DEFINE};

use crate::error::Result;
use crate::gl::{Gl, Texture};
use crate::scene::RenderSettings;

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
    /// Its shaders, each with every variant it may draw with.
    pub programs: &'static [&'static Shader],
    /// Its teaching views.
    pub views: &'static [ViewDesc],
}

/// A pass: made once per renderer; draws with the variants of its [`Shader`]s, got from
/// [`Programs`].
pub trait Pass: Sized {
    /// What the pass declares about itself.
    const INFO: PassInfo;
    /// Makes the pass (its targets may be made later, at the frame's size).
    fn new(gl: &Gl) -> Result<Self>;
    /// The texture it calls `name`, if it made one this frame (for the teaching views).
    fn output(&self, _name: &str) -> Option<&Texture> {
        None
    }
    /// Whether, as `settings` set it, the pass reads the frame's luminance after the lights
    /// (a post pass in HDR): then the frame is not fused, for the fused frame has none.
    fn reads_luminance(_settings: &RenderSettings) -> bool {
        false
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

            /// Whether a pass, as `settings` set it, reads the luminance after the lights.
            fn read_luminance(settings: &RenderSettings) -> bool {
                false $(|| <$module::$ty as Pass>::reads_luminance(settings))*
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
        bloom::BloomPass,
        tonemap::TonemapPass,
        fxaa::FxaaPass,
        data::DataPass,
    ],
    views: inspect::InspectPass,
}
