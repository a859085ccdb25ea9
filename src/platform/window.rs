//! A window with an OpenGL 3.3 core context (winit + glutin-winit, X11 or Wayland): the
//! viewer's platform layer, where its `unsafe` lives.

use crate::error::{Error, Result};
use glutin::config::ConfigTemplateBuilder;
use glutin::context::{
    ContextApi, ContextAttributesBuilder, GlProfile, PossiblyCurrentContext, Version,
};
use glutin::display::GetGlDisplay;
use glutin::prelude::*;
use glutin::surface::{Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// A window, its surface and a current GL context on it. Drop the GL objects made from `gl`
/// first.
pub struct WindowContext {
    /// The window.
    pub window: Window,
    /// Its GL surface.
    pub surface: Surface<WindowSurface>,
    /// The context, current on the surface.
    pub context: PossiblyCurrentContext,
    /// The GL function table.
    pub gl: glow::Context,
    /// The same context's function table in the glow version the viewer's panel (egui_glow)
    /// draws with.
    pub panel_gl: std::sync::Arc<glow_egui::Context>,
}

impl WindowContext {
    /// Opens a window of `size` with a current OpenGL 3.3 core context, not synchronised to
    /// the display (frame pacing is measured, not throttled).
    pub fn new(event_loop: &ActiveEventLoop, size: PhysicalSize<u32>) -> Result<Self> {
        let attributes = Window::default_attributes()
            .with_title("pbr-gl")
            .with_inner_size(size);
        let template = ConfigTemplateBuilder::new().with_alpha_size(8);
        let (window, config) = DisplayBuilder::new()
            .with_window_attributes(Some(attributes))
            .build(event_loop, template, |configs| {
                configs
                    .reduce(|a, b| {
                        if b.num_samples() < a.num_samples() {
                            b
                        } else {
                            a
                        }
                    })
                    .expect("at least one GL config")
            })
            .map_err(|e| Error::Platform(format!("no OpenGL config for a window: {e}")))?;
        let window =
            window.ok_or_else(|| Error::Platform("the window could not be created".into()))?;
        let display = config.display();
        let handle = winit::raw_window_handle::HasWindowHandle::window_handle(&window)
            .map_err(|e| Error::Platform(format!("no window handle: {e}")))?
            .as_raw();
        let attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(Some(handle));
        // SAFETY: the config and the window handle come from the same display.
        let context = unsafe { display.create_context(&config, &attributes) }.map_err(|e| {
            Error::Platform(format!("cannot create an OpenGL 3.3 core context: {e}"))
        })?;
        let surface_attributes = window
            .build_surface_attributes(Default::default())
            .map_err(|e| Error::Platform(format!("no window surface: {e}")))?;
        // SAFETY: as above.
        let surface = unsafe { display.create_window_surface(&config, &surface_attributes) }
            .map_err(|e| Error::Platform(format!("cannot create the window surface: {e}")))?;
        let context = context
            .make_current(&surface)
            .map_err(|e| Error::Platform(format!("cannot make the context current: {e}")))?;
        // Frame pacing is measured, not throttled: don't wait for vertical sync.
        let _ = surface.set_swap_interval(&context, SwapInterval::DontWait);
        // SAFETY: the context is current; function pointers come from its display.
        let gl =
            unsafe { glow::Context::from_loader_function_cstr(|s| display.get_proc_address(s)) };
        // SAFETY: as above, the same context.
        let panel_gl = unsafe {
            glow_egui::Context::from_loader_function_cstr(|s| display.get_proc_address(s))
        };
        Ok(WindowContext {
            window,
            surface,
            context,
            gl,
            panel_gl: std::sync::Arc::new(panel_gl),
        })
    }
}
