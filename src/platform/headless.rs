//! A headless OpenGL 3.3 core context through EGL device enumeration: no window, no X server.
//!
//! Mesa exposes its software rasterizer (llvmpipe) as an EGL device with the extension
//! `EGL_MESA_device_software`; GPUs appear as further devices. The software device gives the
//! same pixels on every machine with the same Mesa, so it is the default for tests.

use crate::error::{Error, Result};
use crate::gl::Gl;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;
use std::rc::Rc;

/// Which EGL device to render on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeviceChoice {
    /// Mesa's software rasterizer: reproducible pixels (the default).
    #[default]
    Software,
    /// The first hardware device; an error if there is none.
    Hardware,
    /// A hardware device if there is one, else the software one.
    Auto,
}

impl std::str::FromStr for DeviceChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "software" => Ok(DeviceChoice::Software),
            "hardware" => Ok(DeviceChoice::Hardware),
            "auto" => Ok(DeviceChoice::Auto),
            _ => Err(format!(
                "unknown device {s:?}: use \"software\" (Mesa llvmpipe), \"hardware\" or \"auto\""
            )),
        }
    }
}

impl std::fmt::Display for DeviceChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DeviceChoice::Software => "software",
            DeviceChoice::Hardware => "hardware",
            DeviceChoice::Auto => "auto",
        })
    }
}

const SOFTWARE_EXTENSION: &str = "EGL_MESA_device_software";

/// An OpenGL context that is current on this thread, with no surface (render into framebuffers).
pub struct HeadlessContext {
    gl: Gl,
    // Kept alive for as long as `gl` is used; dropped after it (field order).
    _context: PossiblyCurrentContext,
    _display: Display,
    /// `GL_RENDERER`, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub renderer: String,
    /// `GL_VERSION`.
    pub version: String,
    /// The EGL device's name or vendor, and whether it is the software one.
    pub device: String,
}

impl HeadlessContext {
    /// Makes a context on the chosen device and makes it current on this thread. A context
    /// cannot move to another thread: make one per thread.
    pub fn new(choice: DeviceChoice) -> Result<Self> {
        let devices: Vec<Device> = Device::query_devices()
            .map_err(|e| Error::Platform(format!("EGL device enumeration failed ({e})")))?
            .collect();
        if devices.is_empty() {
            return Err(Error::Platform("EGL lists no devices".into()));
        }
        let is_software = |d: &Device| d.extensions().contains(SOFTWARE_EXTENSION);
        let software = devices.iter().find(|d| is_software(d));
        let hardware = devices.iter().find(|d| !is_software(d));
        let device = match choice {
            DeviceChoice::Software => software.ok_or_else(|| {
                Error::Platform(format!(
                    "no software EGL device (Mesa's llvmpipe) among {} device(s); use --device hardware",
                    devices.len()
                ))
            })?,
            DeviceChoice::Hardware => hardware.ok_or_else(|| {
                Error::Platform("no hardware EGL device; use --device software".into())
            })?,
            DeviceChoice::Auto => hardware.or(software).expect("the list is not empty"),
        };
        let device_name = match (device.name().or(device.vendor()), is_software(device)) {
            (Some(name), soft) => {
                format!("{name} ({})", if soft { "software" } else { "hardware" })
            }
            (None, true) => "Mesa software device (EGL_MESA_device_software)".to_string(),
            (None, false) => match device.drm_render_device_node_path() {
                Some(node) => format!("hardware device {}", node.display()),
                None => "unnamed hardware device".to_string(),
            },
        };
        // SAFETY: the device comes from EGL's own enumeration; no native display is involved.
        let display = unsafe { Display::with_device(device, None) }.map_err(|e| {
            Error::Platform(format!("cannot open EGL display on {device_name}: {e}"))
        })?;
        let template = ConfigTemplateBuilder::new()
            .with_surface_type(ConfigSurfaceTypes::empty())
            .with_api(Api::OPENGL)
            .build();
        // SAFETY: the template is valid and the display alive.
        let config = unsafe { display.find_configs(template) }
            .map_err(|e| {
                Error::Platform(format!("no EGL config for OpenGL on {device_name}: {e}"))
            })?
            .next()
            .ok_or_else(|| Error::Platform(format!("no EGL config for OpenGL on {device_name}")))?;
        let attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(None);
        // SAFETY: config from this display; no raw window handle.
        let context = unsafe { display.create_context(&config, &attributes) }
            .map_err(|e| {
                Error::Platform(format!(
                    "cannot create an OpenGL 3.3 core context on {device_name}: {e}"
                ))
            })?
            .make_current_surfaceless()
            .map_err(|e| Error::Platform(format!("cannot make the context current: {e}")))?;
        // SAFETY: the context is current; function pointers come from its display.
        let gl = unsafe {
            glow::Context::from_loader_function_cstr(|name| display.get_proc_address(name))
        };
        let (version, renderer) = crate::gl::describe(&gl);
        log::info!("EGL device: {device_name}; GL_RENDERER: {renderer}; GL_VERSION: {version}");
        Ok(HeadlessContext {
            gl: Rc::new(gl),
            _context: context,
            _display: display,
            renderer,
            version,
            device: device_name,
        })
    }

    /// The GL function table of this context.
    pub fn gl(&self) -> &Gl {
        &self.gl
    }

    /// Makes this context current on this thread again, after another context was made current
    /// on it: [`crate::HeadlessRenderer`] does before each use and when dropped, and the peer
    /// benchmark (`benches/peer-threed`) alternates three-d's context with a renderer's. Only
    /// the thread that made the context may call this.
    pub fn make_current(&self) -> Result<()> {
        self._context
            .make_current_surfaceless()
            .map_err(|e| Error::Platform(format!("cannot make the context current again: {e}")))
    }

    /// The address of the GL function `name` on this context, for a second GL binding on it
    /// (the peer benchmark, `benches/peer-threed`, draws three-d through its own glow).
    pub fn proc_address(&self, name: &std::ffi::CStr) -> *const std::ffi::c_void {
        self._display.get_proc_address(name)
    }
}
