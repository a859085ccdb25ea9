//! Where a GL context comes from. Headless: an EGL device display with no surface at all; for
//! the viewer, a window. All the `unsafe` of context creation lives here.

mod headless;
#[cfg(feature = "viewer")]
mod window;

pub use headless::{DeviceChoice, HeadlessContext};
#[cfg(feature = "viewer")]
pub use window::WindowContext;
