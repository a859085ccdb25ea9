//! The viewer's panel (`u` shows and hides it; `pbr-gl view --ui` opens with it): pick an
//! object and edit its albedo, metalness and roughness live, tint and scale the lights, set
//! the exposure, turn passes on and off, and read the last frame's pass timings. egui, drawn
//! by egui_glow over the window after the frame is shown, its input through egui-winit.

use crate::color::{linear_to_srgb, srgb_to_linear};
use crate::error::{Error, Result};
use crate::render::PassTimes;
use crate::scene::declared::Control;
use crate::scene::{ColorMap, Object, ScalarMap};
use glam::Vec3;
use std::sync::Arc;
use std::time::Instant;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The panel: egui's context, its window input and its painter.
pub struct Panel {
    ctx: egui::Context,
    state: egui_winit::State,
    painter: egui_glow::Painter,
    /// Whether it is shown.
    pub visible: bool,
    /// Milliseconds spent on the panel (layout, tessellation, drawing), summed, and frames.
    spent: (f64, u32),
}

/// What the panel shows and edits, borrowed from the viewer for one frame.
pub struct PanelModel<'a> {
    /// The scene's objects (edited in place).
    pub objects: &'a mut [Object],
    /// Their materials as loaded, for "reset".
    pub originals: &'a [Object],
    /// The object being edited.
    pub selected: &'a mut usize,
    /// The render settings: each declared setting with a panel control is edited here.
    pub settings: &'a mut crate::scene::RenderSettings,
    /// Every light's colour is multiplied by this (linear RGB).
    pub light_tint: &'a mut Vec3,
    /// Every light's intensity is multiplied by this.
    pub light_gain: &'a mut f32,
    /// The lights cast shadows.
    pub shadows: &'a mut bool,
    /// The environment on, when the scene has one.
    pub environment: Option<&'a mut bool>,
    /// The last frame's pass times.
    pub times: Option<&'a PassTimes>,
    /// The smoothed frame time, ms.
    pub frame_ms: f32,
}

/// What the panel changed that needs an upload.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Changed {
    /// This object's material.
    pub object: Option<usize>,
    /// The environment was turned on or off.
    pub environment: bool,
}

impl Panel {
    /// A panel for `window`, drawing through `gl` (the window's context).
    pub fn new(
        event_loop: &ActiveEventLoop,
        window: &Window,
        gl: Arc<glow_egui::Context>,
        visible: bool,
    ) -> Result<Self> {
        let painter = egui_glow::Painter::new(gl, "", None, false)
            .map_err(|e| Error::Platform(format!("the viewer's panel cannot draw: {e}")))?;
        let ctx = egui::Context::default();
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            event_loop,
            Some(window.scale_factor() as f32),
            event_loop.system_theme(),
            Some(painter.max_texture_side()),
        );
        Ok(Panel {
            ctx,
            state,
            painter,
            visible,
            spent: (0.0, 0),
        })
    }

    /// Passes a window event to the panel; `true` when the panel used it (the viewer then
    /// leaves it alone: a drag on a slider does not orbit the camera).
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        self.visible && self.state.on_window_event(window, event).consumed
    }

    /// Lays the panel out over `model` and draws it on the window's framebuffer.
    pub fn draw(&mut self, window: &Window, model: &mut PanelModel) -> Changed {
        let start = Instant::now();
        let input = self.state.take_egui_input(window);
        let mut changed = Changed::default();
        let output = self.ctx.run(input, |ctx| layout(ctx, model, &mut changed));
        self.state
            .handle_platform_output(window, output.platform_output);
        for (id, delta) in &output.textures_delta.set {
            self.painter.set_texture(*id, delta);
        }
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let size: [u32; 2] = window.inner_size().into();
        self.painter
            .paint_primitives(size, output.pixels_per_point, &primitives);
        for id in &output.textures_delta.free {
            self.painter.free_texture(*id);
        }
        self.spent.0 += start.elapsed().as_secs_f64() * 1e3;
        self.spent.1 += 1;
        changed
    }

    /// Mean milliseconds a frame the panel took (CPU side: layout, tessellation, the GL
    /// calls), and over how many frames.
    pub fn cost(&self) -> (f64, u32) {
        (self.spent.0 / self.spent.1.max(1) as f64, self.spent.1)
    }
}

impl Drop for Panel {
    fn drop(&mut self) {
        self.painter.destroy();
    }
}

/// A linear colour edited as sRGB (as colour pickers show colours).
fn color_edit(ui: &mut egui::Ui, linear: &mut [f32; 3]) -> bool {
    let mut srgb = linear.map(|c| linear_to_srgb(c as f64) as f32);
    let changed = ui.color_edit_button_rgb(&mut srgb).changed();
    if changed {
        *linear = srgb.map(|c| srgb_to_linear(c as f64) as f32);
    }
    changed
}

/// A one-channel map: a slider for a value, a button that replaces a map by one.
fn scalar_edit(ui: &mut egui::Ui, name: &str, map: &mut ScalarMap) -> bool {
    match map {
        ScalarMap::Constant(v) => ui.add(egui::Slider::new(v, 0.0..=1.0).text(name)).changed(),
        _ => {
            ui.horizontal(|ui| {
                ui.label(format!("{name}: a map"));
                let replace = ui.button("replace by 0.5").clicked();
                if replace {
                    *map = ScalarMap::Constant(0.5);
                }
                replace
            })
            .inner
        }
    }
}

/// The declared settings that have a panel control, in their order.
fn controlled() -> impl Iterator<Item = &'static crate::scene::declared::Setting> {
    crate::scene::declared::all()
        .iter()
        .copied()
        .filter(|s| s.control.is_some())
}

fn layout(ctx: &egui::Context, m: &mut PanelModel, changed: &mut Changed) {
    egui::Window::new("pbr-gl  (u hides)")
        .default_pos([8.0, 8.0])
        .default_width(240.0)
        .show(ctx, |ui| {
            ui.label(format!("{:.1} ms a frame", m.frame_ms));
            ui.collapsing("passes", |ui| {
                if let Some(times) = m.times {
                    egui::Grid::new("times").show(ui, |ui| {
                        for (name, seconds) in times.iter().filter(|(_, s)| *s > 0.0) {
                            ui.label(name);
                            ui.label(format!("{:.2} ms", seconds * 1e3));
                            ui.end_row();
                        }
                    });
                }
                for s in controlled() {
                    if let Control::Toggle { get, set } = s.control.expect("filtered") {
                        let mut on = get(m.settings);
                        if ui.checkbox(&mut on, s.key).on_hover_text(s.doc).changed() {
                            set(m.settings, on);
                        }
                    }
                }
                ui.checkbox(m.shadows, "shadows");
                if let Some(on) = m.environment.as_deref_mut() {
                    changed.environment |= ui.checkbox(on, "environment").changed();
                }
            });
            ui.separator();
            if !m.objects.is_empty() {
                let sel = (*m.selected).min(m.objects.len() - 1);
                egui::ComboBox::from_label("object")
                    .selected_text(m.objects[sel].name.clone())
                    .show_ui(ui, |ui| {
                        for (i, o) in m.objects.iter().enumerate() {
                            ui.selectable_value(m.selected, i, o.name.clone());
                        }
                    });
                let sel = (*m.selected).min(m.objects.len() - 1);
                let material = &mut m.objects[sel].material;
                let mut edited = false;
                ui.horizontal(|ui| match &mut material.albedo {
                    ColorMap::Constant(c) => {
                        ui.label("albedo");
                        edited |= color_edit(ui, c);
                    }
                    ColorMap::Image(_) => {
                        ui.label("albedo: a map");
                        if ui.button("replace by a colour").clicked() {
                            material.albedo = ColorMap::Constant([0.5; 3]);
                            edited = true;
                        }
                    }
                });
                edited |= scalar_edit(ui, "metalness", &mut material.metalness);
                edited |= scalar_edit(ui, "roughness", &mut material.roughness);
                if ui.button("reset the material").clicked() {
                    *material = m.originals[sel].material.clone();
                    edited = true;
                }
                if edited {
                    changed.object = Some(sel);
                }
            }
            ui.separator();
            ui.horizontal(|ui| {
                ui.label("light colour");
                let mut tint = m.light_tint.to_array();
                if color_edit(ui, &mut tint) {
                    *m.light_tint = Vec3::from_array(tint);
                }
            });
            ui.add(
                egui::Slider::new(m.light_gain, 0.01..=10.0)
                    .logarithmic(true)
                    .text("light intensity ×"),
            );
            for s in controlled() {
                if let Control::Slider {
                    get,
                    set,
                    min,
                    max,
                    log,
                } = s.control.expect("filtered")
                {
                    let mut v = get(m.settings);
                    let slider = egui::Slider::new(&mut v, min..=max)
                        .logarithmic(log)
                        .text(s.key);
                    if ui.add(slider).on_hover_text(s.doc).changed() {
                        set(m.settings, v);
                    }
                }
            }
        });
}
