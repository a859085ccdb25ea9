//! Where a GL context comes from. Headless: an EGL device display with no surface at all.

mod headless;

pub use headless::{DeviceChoice, HeadlessContext};
