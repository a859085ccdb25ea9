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

macro_rules! shader {
    ($name:literal) => {
        ShaderSource {
            name: $name,
            text: include_str!(concat!("../../shaders/", $name)),
        }
    };
}

/// Every GLSL file, built into the binary so that it runs from any working directory.
pub mod shaders {
    use super::ShaderSource;
    /// Shared Cook-Torrance BRDF.
    pub const BRDF: ShaderSource = shader!("brdf.glsl");
    /// Material sampling through G-buffer uvs.
    pub const MATERIAL: ShaderSource = shader!("material.glsl");
    /// Fullscreen triangle.
    pub const FULLSCREEN_VERT: ShaderSource = shader!("fullscreen.vert");
    /// G-buffer pass.
    pub const GBUFFER_VERT: ShaderSource = shader!("gbuffer.vert");
    /// G-buffer pass.
    pub const GBUFFER_FRAG: ShaderSource = shader!("gbuffer.frag");
    /// Shadow pass.
    pub const SHADOW_VERT: ShaderSource = shader!("shadow.vert");
    /// Shadow pass.
    pub const SHADOW_FRAG: ShaderSource = shader!("shadow.frag");
    /// Ambient term.
    pub const AMBIENT_FRAG: ShaderSource = shader!("ambient.frag");
    /// Per-light Cook-Torrance pass.
    pub const LIGHTING_FRAG: ShaderSource = shader!("lighting.frag");
    /// Teaching views.
    pub const INSPECT_FRAG: ShaderSource = shader!("inspect.frag");
    /// Final pass.
    pub const TONEMAP_FRAG: ShaderSource = shader!("tonemap.frag");
    /// Files that may be `#include`d.
    pub const LIBRARY: &[ShaderSource] = &[BRDF, MATERIAL];
}
