//! # pbr-gl
//!
//! The physically based renderer of Jameson & Sartor, "Physically Based Rendering" (2017), on
//! OpenGL 3.3 core: a deferred G-buffer, per-light shadow and Cook-Torrance lighting passes added
//! into an HDR luminance buffer, then tone mapping and gamma. It renders headless through EGL
//! (Mesa's llvmpipe needs no GPU and no X server), so it can take screenshots in CI.
//!
//! ```no_run
//! use pbr_gl::{compare, HeadlessRenderer, Scene};
//!
//! # fn main() -> pbr_gl::Result<()> {
//! let mut renderer = HeadlessRenderer::new(pbr_gl::DeviceChoice::Software)?;
//! let mut scene = Scene::default_scene()?;
//! scene.render.width = 256;
//! scene.render.height = 256;
//! let frame = renderer.render(&scene, 0.0)?;
//! // frame.image is an image::RgbaImage, frame.luminance the HDR floats before tone mapping.
//! compare::compare_with_golden(&frame.image, "tests/golden/default.png".as_ref(), compare::DEFAULT_THRESHOLDS)?;
//! # Ok(()) }
//! ```
#![warn(missing_docs)]

pub mod assets;
pub mod brdf;
pub mod compare;
mod error;
pub mod gl;
pub mod output;
pub mod platform;
pub mod render;
pub mod scene;

pub use error::{Error, Result};
pub use platform::{DeviceChoice, HeadlessContext};
pub use render::{Frame, GpuScene, Renderer, View};
pub use scene::{Camera, Gamma, Material, MeshData, Object, PointLight, RenderSettings, Scene};

/// A renderer with its own headless context: the few lines a screenshot test needs.
/// Not `Send`: make one per thread.
pub struct HeadlessRenderer {
    // Dropped before the context (field order): its GL objects need the context current.
    renderer: Renderer,
    context: HeadlessContext,
}

impl HeadlessRenderer {
    /// Makes a headless context on the chosen EGL device and compiles the renderer's shaders.
    pub fn new(device: DeviceChoice) -> Result<Self> {
        let context = HeadlessContext::new(device)?;
        let renderer = Renderer::new(context.gl().clone())?;
        Ok(HeadlessRenderer { renderer, context })
    }

    /// Uploads `scene` and renders it with its lights at time `t` seconds.
    pub fn render(&mut self, scene: &Scene, t: f32) -> Result<Frame> {
        let gpu = self.renderer.upload(scene)?;
        self.renderer.render(&gpu, &View::of(scene, t))
    }

    /// The renderer, for uploading once and rendering many views.
    pub fn renderer(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// The context (device name, `GL_RENDERER`, `GL_VERSION`).
    pub fn context(&self) -> &HeadlessContext {
        &self.context
    }
}
