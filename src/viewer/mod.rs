//! `pbr-gl view`: the same renderer in a window (winit + glutin, X11 or Wayland), with the
//! original program's controls and every teaching view on a key.
//!
//! | input | does |
//! |---|---|
//! | drag (left button) | orbit, 0.2°/pixel, φ clamped to ±89° |
//! | scroll | zoom, `distance *= exp(−0.1 · lines)` |
//! | Esc | quit |
//! | `c` | toggle random light colours |
//! | Up / Down | exposure × 1.1 / × 0.9 |
//! | Right / Left | gamma × 1.05 / × 0.95 |
//! | `m` | show the next object alone, then all together |
//! | Space | pause / resume time |
//! | `+` / `-` | add / remove a light of the orbiting rig |
//! | 1 … 9, 0 | the first ten views: final, position, normal, uv, albedo, metalness, roughness, occlusion, ao, shadow k |
//! | `v` / `V` | next / previous view, through every view (`pbr-gl render --help` lists them) |
//! | Tab | next light k (for the shadow and light views) |
//! | `h` | list the controls and views in the log |
//! | F12 or `p` | save a screenshot of the final image (PNG, window size) |
//! | `u` | show / hide the panel: object materials, lights, exposure, passes, pass timings |

use crate::error::{Error, Result};
use crate::render::{GpuScene, Inspect, Renderer, View};
use crate::scene::{Gamma, OrbitRig, Scene};
use glam::Vec3;
use glutin::context::PossiblyCurrentContext;
use glutin::prelude::*;
use glutin::surface::{Surface, WindowSurface};
use std::num::NonZeroU32;
use std::path::PathBuf;
use std::rc::Rc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

mod keys;
mod soak;
mod watch;

use soak::Soak;
use watch::ShaderWatch;

/// How to run the viewer.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    /// Stop after rendering this many frames (for scripted runs and tests).
    pub frames: Option<u32>,
    /// Freeze time at this value (seconds) instead of running the clock.
    pub time: Option<f32>,
    /// Save the final image here when the viewer stops.
    pub screenshot: Option<PathBuf>,
    /// Ask for a new window size (width, height) when frame `.0` is reached.
    pub resize: Option<(u32, u32, u32)>,
    /// The first teaching view.
    pub view: Option<Inspect>,
    /// Read the shaders from this folder and reload them when a file changes.
    pub watch_shaders: Option<PathBuf>,
    /// A soak run: a new window size every 100 frames and a shader reload every 1,000; at the
    /// end, the growth of resident memory after the first 100 frames and of GL names is logged.
    pub soak: bool,
    /// Open with the panel shown (`u` toggles it).
    pub ui: bool,
}

/// Parses `--resize WIDTHxHEIGHT@FRAME` into `(frame, width, height)`.
pub fn parse_resize(s: &str) -> std::result::Result<(u32, u32, u32), String> {
    let bad = || format!("{s:?}: write WIDTHxHEIGHT@FRAME, e.g. 640x480@10");
    let (size, frame) = s.split_once('@').ok_or_else(bad)?;
    let (w, h) = size.split_once('x').ok_or_else(bad)?;
    let n = |v: &str| v.trim().parse::<u32>().map_err(|_| bad());
    let (w, h, f) = (n(w)?, n(h)?, n(frame)?);
    let max = crate::scene::MAX_SIZE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(bad());
    }
    Ok((f, w, h))
}

/// Opens a window on `scene` and runs until it is closed (or `options.frames` are done).
pub fn run(scene: Scene, options: ViewerOptions) -> Result<()> {
    let event_loop = EventLoop::new().map_err(|e| {
        Error::Platform(format!(
            "cannot open a window ({e}); is there a display (X11 DISPLAY or WAYLAND_DISPLAY)? \
             Headless machines can use `pbr-gl render`, or run the viewer under `xvfb-run -a`"
        ))
    })?;
    let mut app = App::new(scene, options);
    event_loop
        .run_app(&mut app)
        .map_err(|e| Error::Platform(format!("the window's event loop failed: {e}")))?;
    match app.error.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The GL side of the window. Field order is drop order: GL objects before the context.
struct Gl {
    panel: crate::ui::Panel,
    gpu: GpuScene,
    renderer: Renderer,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
}

struct App {
    scene: Scene,
    options: ViewerOptions,
    gl: Option<Gl>,
    error: Option<Error>,
    // What is shown and how.
    camera: crate::scene::Camera,
    gamma: Gamma,
    view: Inspect,
    light_k: usize,
    alone: Option<usize>,
    random_colours: bool,
    light_count: Option<u32>,
    // Time and input.
    time: f32,
    paused: bool,
    last: Option<Instant>,
    drag: Option<(f64, f64)>,
    cursor: (f64, f64),
    minimised: bool,
    frames: u32,
    frame_ms: f32,
    title_at: Option<Instant>,
    watch: Option<ShaderWatch>,
    soak: Soak,
    // The panel's edits.
    originals: Vec<crate::scene::Object>,
    selected: usize,
    light_tint: Vec3,
    light_gain: f32,
    shadows: bool,
    environment_on: bool,
}

impl App {
    fn new(scene: Scene, options: ViewerOptions) -> Self {
        App {
            camera: scene.camera,
            gamma: scene.render.gamma,
            view: options.view.unwrap_or(Inspect::FINAL),
            light_k: 0,
            alone: None,
            random_colours: false,
            light_count: None,
            time: options.time.unwrap_or(0.0),
            paused: options.time.is_some(),
            last: None,
            drag: None,
            cursor: (0.0, 0.0),
            minimised: false,
            frames: 0,
            frame_ms: 0.0,
            title_at: None,
            watch: options.watch_shaders.clone().map(ShaderWatch::new),
            soak: Soak::default(),
            originals: scene.objects.clone(),
            selected: 0,
            light_tint: Vec3::ONE,
            light_gain: 1.0,
            shadows: true,
            environment_on: true,
            gl: None,
            error: None,
            scene,
            options,
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: Error) {
        self.error = Some(e);
        event_loop.exit();
    }

    /// The scene as currently shown (one object alone, or all; the environment unless the
    /// panel turned it off).
    fn shown_scene(&self) -> Scene {
        let mut s = self.scene.clone();
        if let Some(i) = self.alone {
            s.objects = vec![s.objects[i].clone()];
        }
        if !self.environment_on {
            s.environment = None;
        }
        s
    }

    /// Applies the panel's changes: an object's material uploaded again, or the whole scene
    /// for the environment.
    fn apply(&mut self, changed: crate::ui::Changed) -> Result<()> {
        if changed.environment {
            let scene = self.shown_scene();
            if let Some(gl) = self.gl.as_mut() {
                gl.gpu = gl.renderer.upload(&scene)?;
            }
        }
        if let (Some(i), Some(gl)) = (changed.object, self.gl.as_mut()) {
            // With one object alone, the GPU scene holds only that one, at index 0.
            let index = match self.alone {
                None => Some(i),
                Some(j) => (i == j).then_some(0),
            };
            if let Some(index) = index {
                let gl_ref = gl.renderer.gl().clone();
                gl.gpu
                    .replace_object(&gl_ref, index, &self.scene.objects[i])?;
            }
        }
        Ok(())
    }

    fn create_gl(&mut self, event_loop: &ActiveEventLoop) -> Result<Gl> {
        let size = PhysicalSize::new(self.scene.render.width, self.scene.render.height);
        let crate::platform::WindowContext {
            window,
            surface,
            context,
            gl: glow,
            panel_gl,
        } = crate::platform::WindowContext::new(event_loop, size)?;
        let (version, renderer_name) = crate::gl::describe(&glow);
        log::info!("window: GL_RENDERER {renderer_name}; GL_VERSION {version}");
        let renderer = match &self.options.watch_shaders {
            Some(dir) => {
                let shaders = crate::render::Shaders::load_dir(dir)?;
                log::info!("watching {} for shader changes", dir.display());
                Renderer::with_shaders(Rc::new(glow), &shaders)?
            }
            None => Renderer::new(Rc::new(glow))?,
        };
        let gpu = renderer.upload(&self.shown_scene())?;
        let panel = crate::ui::Panel::new(event_loop, &window, panel_gl, self.options.ui)?;
        log::info!("press h for the controls, u for the panel");
        Ok(Gl {
            panel,
            gpu,
            renderer,
            surface,
            context,
            window,
        })
    }

    fn frame_view(&self, size: PhysicalSize<u32>) -> View {
        // Only the lights and settings are per frame: the scene (and its maps) is not copied.
        let mut settings = self.scene.render.clone();
        settings.width = size.width;
        settings.height = size.height;
        settings.gamma = self.gamma;
        let mut lights = self.scene.lights.clone();
        let rig = match self.light_count {
            Some(n) => Some(OrbitRig {
                count: n,
                ..self.scene.orbit.unwrap_or_default()
            }),
            None => self.scene.orbit,
        };
        if let Some(rig) = rig {
            lights.extend(rig.lights(self.time));
        }
        if self.random_colours {
            // The original's `c`: random normalised colours, 350/N each, ambient 0.02 in all.
            let n = lights.len().max(1) as f32;
            for (i, l) in lights.iter_mut().enumerate() {
                let h = |k: u32| {
                    let x = (i as u32).wrapping_mul(0x9e37_79b9) ^ k.wrapping_mul(0x85eb_ca6b);
                    let x = (x ^ (x >> 15)).wrapping_mul(0x2c1b_3c6d);
                    ((x ^ (x >> 12)) & 0xffff) as f32 / 65535.0
                };
                l.color = Vec3::new(h(1), h(2), h(3)).normalize_or(Vec3::ONE);
                l.intensity = 350.0 / n;
            }
            settings.ambient = Vec3::splat(0.02);
        }
        for l in &mut lights {
            l.color *= self.light_tint;
            l.intensity *= self.light_gain;
            l.shadow &= self.shadows;
        }
        View {
            camera: self.camera,
            settings,
            lights,
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let dt = self.last.map_or(0.0, |l| (now - l).as_secs_f32());
        self.last = Some(now);
        if !self.paused {
            self.time += dt;
        }
        if let (Some(watch), Some(gl)) = (self.watch.as_mut(), self.gl.as_mut()) {
            if watch.changed() {
                // A compile error is logged; the last good programs keep running.
                match crate::render::Shaders::load_dir(&watch.dir)
                    .and_then(|s| gl.renderer.reload_shaders(&s))
                {
                    Ok(()) => log::info!("shaders reloaded from {}", watch.dir.display()),
                    Err(e) => log::error!("{e}"),
                }
            }
        }
        let Some(gl) = self.gl.as_ref() else { return };
        let size = gl.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return;
        }
        let view = self.frame_view(size);
        let what = self.view;
        let start = Instant::now();
        let gl = self.gl.as_mut().expect("checked");
        gl.renderer.set_timing(gl.panel.visible);
        let caption = match gl.renderer.present(&gl.gpu, &view, what) {
            Ok((fb, caption, _)) => {
                fb.blit_to_default(size.width, size.height);
                caption
            }
            Err(e) => {
                // A view that cannot be drawn (no light k): say so, fall back to the final image.
                log::warn!("{e}");
                self.view = Inspect::FINAL;
                return;
            }
        };
        if let Err(e) = self.draw_panel(size) {
            return self.fail(event_loop, e);
        }
        let gl = self.gl.as_mut().expect("checked");
        if let Err(e) = gl.surface.swap_buffers(&gl.context) {
            let e = Error::Platform(format!("swap_buffers failed: {e}"));
            return self.fail(event_loop, e);
        }
        if let Err(e) = crate::gl::check_error(gl.renderer.gl(), "presenting a frame") {
            return self.fail(event_loop, e);
        }
        let ms = start.elapsed().as_secs_f32() * 1e3;
        self.frame_ms = if self.frames == 0 {
            ms
        } else {
            0.9 * self.frame_ms + 0.1 * ms
        };
        self.frames += 1;
        if self
            .title_at
            .is_none_or(|t| t.elapsed().as_secs_f32() > 0.25)
        {
            self.title_at = Some(Instant::now());
            let gamma = match self.gamma {
                Gamma::Power(g) => format!("{g:.3}"),
                Gamma::Srgb => "sRGB".into(),
            };
            let title = format!(
                "pbr-gl — {:.1} ms — {} lights — exposure {:.3} — gamma {gamma} — {}{}",
                self.frame_ms,
                view.lights.len(),
                self.scene.render.exposure,
                what,
                match self.alone {
                    Some(i) => format!(" — {} alone", self.scene.objects[i].name),
                    None => String::new(),
                }
            );
            gl.window.set_title(&title);
            log::debug!("{title}; {caption}");
        }
        if let Some((at, w, h)) = self.options.resize {
            if self.frames == at {
                log::info!("resizing to {w}x{h}");
                let _ = gl.window.request_inner_size(PhysicalSize::new(w, h));
            }
        }
        if self.options.soak {
            if let Err(e) = self.soak_step() {
                return self.fail(event_loop, e);
            }
        }
        if self.options.frames.is_some_and(|n| self.frames >= n) {
            if let Err(e) = self.finish_run() {
                return self.fail(event_loop, e);
            }
            event_loop.exit();
        }
    }

    /// The panel, when shown, over the window's frame (not yet swapped); its edits applied.
    /// On the scripted run's last frame with a screenshot, the window as seen is saved too.
    fn draw_panel(&mut self, size: PhysicalSize<u32>) -> Result<()> {
        let Some(gl) = self.gl.as_mut().filter(|gl| gl.panel.visible) else {
            return Ok(());
        };
        let has_environment = self.scene.environment.is_some();
        let mut model = crate::ui::PanelModel {
            objects: &mut self.scene.objects,
            originals: &self.originals,
            selected: &mut self.selected,
            settings: &mut self.scene.render,
            light_tint: &mut self.light_tint,
            light_gain: &mut self.light_gain,
            shadows: &mut self.shadows,
            environment: has_environment.then_some(&mut self.environment_on),
            times: gl.renderer.last_times(),
            frame_ms: self.frame_ms,
        };
        let changed = gl.panel.draw(&gl.window, &mut model);
        let last = self.options.frames.is_some_and(|n| self.frames + 1 >= n);
        if let (true, Some(path)) = (last, &self.options.screenshot) {
            let seen =
                crate::gl::Framebuffer::read_default(gl.renderer.gl(), size.width, size.height);
            let path = path.with_file_name(format!(
                "{}-window.png",
                path.file_stem().unwrap_or_default().to_string_lossy()
            ));
            crate::output::write_png(&path, &seen)?;
            log::info!("the window with its panel: {}", path.display());
        }
        self.apply(changed)
    }

    /// The end of a scripted run: the soak's and the panel's figures, the screenshot.
    fn finish_run(&mut self) -> Result<()> {
        if self.options.soak {
            self.soak_report();
        }
        if let Some(gl) = self.gl.as_ref() {
            let (ms, n) = gl.panel.cost();
            if n > 0 {
                log::info!(
                    "panel: {ms:.2} ms a frame (CPU: layout, tessellation, GL calls) over {n} frames"
                );
            }
        }
        log::info!(
            "{} frames, the last at {:.1} ms (smoothed)",
            self.frames,
            self.frame_ms
        );
        match self.options.screenshot.clone() {
            Some(path) => self.screenshot(&path),
            None => Ok(()),
        }
    }

    /// Saves the final image (whatever view is shown) at window size.
    fn screenshot(&mut self, path: &std::path::Path) -> Result<()> {
        let Some(gl) = self.gl.as_ref() else {
            return Ok(());
        };
        let size = gl.window.inner_size();
        let view = self.frame_view(size);
        let gl = self.gl.as_mut().expect("checked");
        // The image alone, as `pbr-gl render` draws it (fused and forward where it may be).
        let image = gl.renderer.render_image(&gl.gpu, &view)?;
        crate::output::write_png(path, &image)?;
        log::info!(
            "screenshot: {} ({}x{})",
            path.display(),
            size.width,
            size.height
        );
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gl.is_some() {
            return;
        }
        match self.create_gl(event_loop) {
            Ok(gl) => self.gl = Some(gl),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Some(gl) = self.gl.as_mut() {
            let redraw_or_size = matches!(
                event,
                WindowEvent::RedrawRequested
                    | WindowEvent::Resized(_)
                    | WindowEvent::CloseRequested
            );
            if gl.panel.on_event(&gl.window, &event) && !redraw_or_size {
                return; // the panel's (a click on a slider, typing in a field)
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                self.minimised = size.width == 0 || size.height == 0;
                if let (Some(gl), Some(w), Some(h)) = (
                    self.gl.as_ref(),
                    NonZeroU32::new(size.width),
                    NonZeroU32::new(size.height),
                ) {
                    gl.surface.resize(&gl.context, w, h);
                    log::debug!("resized to {}x{}", size.width, size.height);
                }
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                self.key(event_loop, event.logical_key)
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.drag = (state == ElementState::Pressed).then_some(self.cursor);
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((x0, y0)) = self.drag {
                    let (dx, dy) = (position.x - x0, position.y - y0);
                    self.camera.theta_deg += 0.2 * dx as f32;
                    self.camera.up = None; // orbiting is about +Y, whatever a glTF camera had
                    self.camera.phi_deg =
                        (self.camera.phi_deg + 0.2 * dy as f32).clamp(-89.0, 89.0);
                    self.drag = Some(self.cursor);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => (p.y / 20.0) as f32,
                };
                self.camera.distance *= (-0.1 * lines).exp();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.minimised {
            // Nothing to draw: sleep until an event (such as the window coming back).
            event_loop.set_control_flow(ControlFlow::Wait);
        } else {
            event_loop.set_control_flow(ControlFlow::Poll);
            if let Some(gl) = &self.gl {
                gl.window.request_redraw();
            }
        }
    }
}
