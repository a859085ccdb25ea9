//! # pbr-gl
//!
//! The physically based renderer of Jameson & Sartor, "Physically Based Rendering" (2017), on
//! OpenGL 3.3 core: a deferred G-buffer, per-light shadow and Cook-Torrance lighting passes added
//! into an HDR luminance buffer, then tone mapping and gamma. It renders headless through EGL
//! (Mesa's llvmpipe needs no GPU and no X server), so it can take screenshots in CI.
//!
//! ```
//! use pbr_gl::{compare, DeviceChoice, HeadlessRenderer, Scene};
//!
//! # fn main() -> pbr_gl::Result<()> {
//! // A headless renderer on Mesa's software device: no window, no X server.
//! let mut renderer = HeadlessRenderer::new(DeviceChoice::Software)?;
//!
//! // A scene: the built-in default, a file (`Scene::load("scene.toml")`), or built in code.
//! let mut scene = Scene::default_scene()?;
//! scene.render.width = 64;
//! scene.render.height = 64;
//!
//! // Render: the 8-bit image, and the HDR luminance before tone mapping.
//! let frame = renderer.render(&scene, 0.0)?;
//! assert_eq!(frame.image.dimensions(), (64, 64));
//! assert!(frame.luminance.pixels().all(|p| p.0.iter().all(|c| c.is_finite())));
//!
//! // Compare with a golden image by FLIP; on failure a heat map is written beside it.
//! # let dir = tempfile::tempdir().unwrap();
//! # let golden = dir.path().join("default-64.png");
//! # pbr_gl::output::write_png(&golden, &frame.image)?; // stands for a committed golden
//! let stats = compare::compare_with_golden(&frame.image, &golden, compare::DEFAULT_THRESHOLDS)?;
//! assert!(stats.mean < 0.01);
//! # Ok(()) }
//! ```
#![warn(missing_docs)]

pub mod assets;
pub mod bench;
pub mod cache;
pub mod color;
#[cfg(feature = "flip")]
pub mod compare;
mod error;
pub mod figure;
#[doc(hidden)]
pub mod fuzzing;
pub mod gl;
pub mod input;
pub mod output;
pub mod platform;
pub mod reference;
pub mod render;
pub mod scene;
#[cfg(feature = "viewer")]
pub mod ui;
#[cfg(feature = "viewer")]
pub mod viewer;

pub use error::{Error, Result};
pub use platform::{DeviceChoice, HeadlessContext};
pub use render::{Frame, GpuScene, Renderer, View};
pub use scene::{
    Camera, Gamma, Light, Material, MeshData, Object, Overrides, RenderSettings, Scene,
};

/// A renderer with its own headless context: the few lines a screenshot test needs.
/// Not `Send`: make one per thread (or several on one: each makes its context current when
/// used, and when dropped, so that its GL objects go with it and no other's).
pub struct HeadlessRenderer {
    // Dropped before the context (field order): its GL objects need the context current.
    renderer: Renderer,
    context: HeadlessContext,
}

impl HeadlessRenderer {
    /// Makes a headless context on the chosen EGL device and compiles the renderer's shaders.
    pub fn new(device: DeviceChoice) -> Result<Self> {
        let start = std::time::Instant::now();
        let context = HeadlessContext::new(device)?;
        let made = start.elapsed();
        let renderer = Renderer::new(context.gl().clone())?;
        log::debug!(
            "start-up: EGL context {:.1} ms, shader programs {:.1} ms",
            made.as_secs_f64() * 1e3,
            (start.elapsed() - made).as_secs_f64() * 1e3
        );
        Ok(HeadlessRenderer { renderer, context })
    }

    /// As [`HeadlessRenderer::new`], while `work` runs on another thread: the command line
    /// loads its scene meanwhile, so that the EGL context and the maps' decoding overlap
    /// (docs/performance.md). Returns both results.
    pub fn new_alongside<T: Send>(
        device: DeviceChoice,
        work: impl FnOnce() -> T + Send,
    ) -> (Result<Self>, T) {
        std::thread::scope(|scope| {
            let worker = scope.spawn(work);
            let renderer = Self::new(device);
            match worker.join() {
                Ok(done) => (renderer, done),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    }

    /// Uploads `scene` and renders it with its lights at time `t` seconds.
    pub fn render(&mut self, scene: &Scene, t: f32) -> Result<Frame> {
        self.context.make_current()?;
        let gpu = self.renderer.upload(scene)?;
        self.renderer.render(&gpu, &View::of(scene, t))
    }

    /// The renderer, for uploading once and rendering many views; its context made current
    /// on this thread first (as [`HeadlessRenderer::render`] does), so that several renderers
    /// on one thread each draw on their own. A `&mut Renderer` taken from one renderer is not
    /// to be used after another renderer's context was made current: take it again.
    pub fn renderer(&mut self) -> &mut Renderer {
        if let Err(e) = self.context.make_current() {
            log::error!("{e}"); // the context's own thread: EGL has no reason to refuse
        }
        &mut self.renderer
    }

    /// The context (device name, `GL_RENDERER`, `GL_VERSION`).
    pub fn context(&self) -> &HeadlessContext {
        &self.context
    }
}

impl Drop for HeadlessRenderer {
    /// Makes the context current before the renderer's GL objects are deleted (the fields
    /// drop after this): with another renderer's context current, the same names are its.
    fn drop(&mut self) {
        if let Err(e) = self.context.make_current() {
            log::error!("{e}");
        }
    }
}
