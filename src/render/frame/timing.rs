//! The frame's pass times: each timed pass's wall clock, waited for.

use crate::render::PASSES;

use crate::gl::{self};

/// Wall-clock seconds spent in each timed pass of a frame ([`crate::render::Renderer::draw_timed`]), by the
/// passes' names ([`crate::render::PassInfo::name`]) in frame order, after `setup` (resizing targets).
#[derive(Clone, Debug, PartialEq)]
pub struct PassTimes {
    slots: Vec<(&'static str, f64)>,
}

impl Default for PassTimes {
    fn default() -> Self {
        let mut slots = vec![("setup", 0.0)];
        slots.extend(PASSES.iter().filter(|p| p.timed).map(|p| (p.name, 0.0)));
        PassTimes { slots }
    }
}

impl PassTimes {
    /// Every slot's name, in frame order.
    pub fn names() -> Vec<&'static str> {
        Self::default().slots.iter().map(|(n, _)| *n).collect()
    }

    /// Adds `seconds` to the slot `name` (ignored if there is no such slot).
    pub fn add(&mut self, name: &str, seconds: f64) {
        if let Some((_, t)) = self.slots.iter_mut().find(|(n, _)| *n == name) {
            *t += seconds;
        }
    }

    /// The seconds of the slot `name` (0 if there is none).
    pub fn get(&self, name: &str) -> f64 {
        self.slots
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(0.0, |(_, t)| *t)
    }

    /// The slots, in frame order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.slots.iter().copied()
    }

    /// The whole frame.
    pub fn total(&self) -> f64 {
        self.slots.iter().map(|(_, t)| t).sum()
    }
}

/// Times passes when asked to: waits for the GPU (`glFinish`) at each lap and adds the wall
/// clock since the last one. Timer queries are not used: llvmpipe's are wrong.
pub(super) struct Clock<'a> {
    gl: &'a glow::Context,
    times: Option<&'a mut PassTimes>,
    last: std::time::Instant,
}

impl<'a> Clock<'a> {
    pub(super) fn new(gl: &'a glow::Context, times: Option<&'a mut PassTimes>) -> Self {
        Clock {
            gl,
            times,
            last: std::time::Instant::now(),
        }
    }

    pub(super) fn lap(&mut self, slot: &str) {
        if let Some(t) = self.times.as_deref_mut() {
            gl::finish(self.gl);
            let now = std::time::Instant::now();
            t.add(slot, (now - self.last).as_secs_f64());
            self.last = now;
        }
    }
}
