//! `--soak`: resizes and shader reloads on a schedule, and what grew meanwhile.

use super::App;
use crate::error::Result;
use winit::dpi::PhysicalSize;

/// What a soak run measures.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Soak {
    /// Resident memory (KiB) and live GL objects after warm-up.
    pub(super) start: Option<(u64, usize)>,
    pub(super) reloads: u32,
    pub(super) resizes: u32,
}

impl App {
    /// The soak run's events at this frame: warm-up mark, resizes, shader reloads.
    pub(super) fn soak_step(&mut self) -> Result<()> {
        let Some(gl) = self.gl.as_mut() else {
            return Ok(());
        };
        let f = self.frames;
        if f == 100 {
            self.soak.start = Some((
                crate::gl::resident_kib(),
                crate::gl::live_objects(gl.renderer.gl()),
            ));
        }
        if f % 100 == 50 {
            let k = f / 100 % 4;
            let size = PhysicalSize::new(96 + 32 * k, 80 + 16 * (3 - k));
            let _ = gl.window.request_inner_size(size);
            self.soak.resizes += 1;
        }
        if f % 1000 == 500 {
            gl.renderer
                .reload_shaders(&crate::render::Shaders::builtin())?;
            self.soak.reloads += 1;
        }
        Ok(())
    }

    pub(super) fn soak_report(&mut self) {
        let Some(gl) = self.gl.as_ref() else {
            return;
        };
        let Some((rss0, live0)) = self.soak.start else {
            log::warn!("soak: fewer than 100 frames, nothing measured");
            return;
        };
        let live = crate::gl::live_objects(gl.renderer.gl());
        let rss = crate::gl::resident_kib();
        let growth = rss as f64 / rss0.max(1) as f64 - 1.0;
        log::info!(
            "soak: {} frames, {} resizes, {} shader reloads; resident memory {} KiB after 100 frames, {} KiB at the end ({:+.2}%); live GL objects {live0} after 100 frames, {live} at the end",
            self.frames,
            self.soak.resizes,
            self.soak.reloads,
            rss0,
            rss,
            growth * 100.0
        );
    }
}
