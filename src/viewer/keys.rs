//! The keyboard controls (the original's, and one key per view).

use super::App;
use crate::render::Inspect;
use crate::scene::Gamma;
use std::path::PathBuf;
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};

impl App {
    pub(super) fn key(&mut self, event_loop: &ActiveEventLoop, key: Key) {
        let views = Inspect::all();
        match key {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Named(NamedKey::ArrowUp) => self.scene.render.exposure *= 1.1,
            Key::Named(NamedKey::ArrowDown) => self.scene.render.exposure *= 0.9,
            Key::Named(NamedKey::ArrowRight) | Key::Named(NamedKey::ArrowLeft) => {
                let g = match self.gamma {
                    Gamma::Power(g) => g,
                    Gamma::Srgb => 2.2,
                };
                let f = if key == Key::Named(NamedKey::ArrowRight) {
                    1.05
                } else {
                    0.95
                };
                self.gamma = Gamma::Power(g * f);
            }
            Key::Named(NamedKey::Space) => self.paused = !self.paused,
            Key::Named(NamedKey::Tab) => {
                let n = self.frame_view(PhysicalSize::new(1, 1)).lights.len().max(1);
                self.light_k = (self.light_k + 1) % n;
                self.view = self.view.of_light(self.light_k);
                log::info!("light k = {}", self.light_k);
            }
            Key::Named(NamedKey::F12) => self.save_screenshot(event_loop),
            Key::Character(c) => match c.as_str() {
                "c" => self.random_colours = !self.random_colours,
                "u" => {
                    if let Some(gl) = self.gl.as_mut() {
                        gl.panel.visible = !gl.panel.visible;
                    }
                }
                "p" => self.save_screenshot(event_loop),
                "h" => log_help(),
                "m" => {
                    let n = self.scene.objects.len();
                    self.alone = match self.alone {
                        None if n > 0 => Some(0),
                        Some(i) if i + 1 < n => Some(i + 1),
                        _ => None,
                    };
                    let scene = self.shown_scene();
                    if let Some(gl) = self.gl.as_mut() {
                        match gl.renderer.upload(&scene) {
                            Ok(g) => gl.gpu = g,
                            Err(e) => self.fail(event_loop, e),
                        }
                    }
                }
                "+" | "=" => {
                    let n = self.frame_view(PhysicalSize::new(1, 1)).lights.len() as u32;
                    let fixed = self.scene.lights.len() as u32;
                    self.light_count = Some(n - fixed + 1);
                    log::info!("{} lights", n + 1);
                }
                "-" => {
                    let n = self.frame_view(PhysicalSize::new(1, 1)).lights.len() as u32;
                    let fixed = self.scene.lights.len() as u32;
                    self.light_count = Some((n - fixed).saturating_sub(1));
                    log::info!("{} lights", (n.saturating_sub(1)).max(fixed));
                }
                d if d.len() == 1 && d.as_bytes()[0].is_ascii_digit() => {
                    let i = (d.as_bytes()[0] - b'0') as usize;
                    if let Some(v) = views.get(if i == 0 { 9 } else { i - 1 }) {
                        self.view = v.of_light(self.light_k);
                        log::info!("view: {}", self.view);
                    }
                }
                "v" | "V" => {
                    // Every view, beyond the ten number keys: v next, V (shift) previous.
                    let n = views.len();
                    let at = views.iter().position(|v| v.name() == self.view.name());
                    let i = match (at, c.as_str()) {
                        (Some(i), "v") => (i + 1) % n,
                        (Some(i), _) => (i + n - 1) % n,
                        (None, _) => 0,
                    };
                    self.view = views[i].of_light(self.light_k);
                    log::info!("view: {} — {}", self.view, self.view.desc().about);
                }
                _ => {}
            },
            _ => {}
        }
    }

    pub(super) fn save_screenshot(&mut self, event_loop: &ActiveEventLoop) {
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis());
        let path = PathBuf::from(format!("pbr-gl-{stamp}.png"));
        if let Err(e) = self.screenshot(&path) {
            self.fail(event_loop, e);
        }
    }
}

pub(super) fn log_help() {
    log::info!(
        "controls: drag orbit, scroll zoom, Esc quit, c random light colours, Up/Down exposure, \
         Right/Left gamma, m one object alone / all, Space pause, +/- lights, Tab light k, \
         F12 or p screenshot"
    );
    let views: Vec<String> = Inspect::all()
        .iter()
        .enumerate()
        .map(|(i, v)| match i {
            0..=8 => format!("{} {}", i + 1, v.name()),
            9 => format!("0 {}", v.name()),
            _ => format!("v… {}", v.name()),
        })
        .collect();
    log::info!("views (v / V: next / previous): {}", views.join(", "));
}
