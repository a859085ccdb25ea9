//! One frame, start to end. This is the only place that knows the order of the passes.

use super::gpu_scene::GpuEnvironment;
use super::inspect::{InspectPass, Source};
use super::lighting::{pack_light, LightShadow, LightingPass, ShadowMaps, LOOP_LIGHTS};
use super::shadow::{plan, ShadowMap, ShadowPass, ShadowProjection};
use super::shared::EnvPart;
use super::shared::ObjectDraws;
use super::{GpuScene, Inspect, Pass, Passes, Programs, Shaders, Show, PASSES};
use crate::error::{Error, Result};
use crate::gl::{self, Framebuffer, FullscreenTriangle, Gl};
use crate::scene::environment::Environment;
use crate::scene::{Camera, GBufferLayout, Light, LightingMode, RenderSettings, Scene};
use glam::{Mat4, Vec2, Vec3};
use std::rc::Rc;

/// What to render a [`GpuScene`] with: camera, settings and the lights of this frame.
#[derive(Clone, Debug)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Size, exposure, gamma, ambient, shadow map size.
    pub settings: RenderSettings,
    /// This frame's lights.
    pub lights: Vec<Light>,
}

impl View {
    /// The scene's own camera and settings, with its lights at time `t` seconds.
    pub fn of(scene: &Scene, t: f32) -> Self {
        View {
            camera: scene.camera,
            settings: scene.render,
            lights: scene.lights_at(t),
        }
    }

    fn view_projection(&self) -> Mat4 {
        let s = &self.settings;
        self.camera.projection(s.width as f32 / s.height as f32) * self.camera.view()
    }
}

/// A rendered frame read back from the GPU, rows top-down.
pub struct Frame {
    /// The final 8-bit image.
    pub image: image::RgbaImage,
    /// The luminance buffer before tone mapping: linear radiance, alpha 1.
    pub luminance: image::Rgba32FImage,
}

/// Wall-clock seconds spent in each timed pass of a frame ([`Renderer::draw_timed`]), by the
/// passes' names ([`super::PassInfo::name`]) in frame order, after `setup` (resizing targets).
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
struct Clock<'a> {
    gl: &'a glow::Context,
    times: Option<&'a mut PassTimes>,
    last: std::time::Instant,
}

impl<'a> Clock<'a> {
    fn new(gl: &'a glow::Context, times: Option<&'a mut PassTimes>) -> Self {
        Clock {
            gl,
            times,
            last: std::time::Instant::now(),
        }
    }

    fn lap(&mut self, slot: &str) {
        if let Some(t) = self.times.as_deref_mut() {
            gl::finish(self.gl);
            let now = std::time::Instant::now();
            t.add(slot, (now - self.last).as_secs_f64());
            self.last = now;
        }
    }
}

/// How a frame's lights are drawn: each light with its shadow projection, either in a pass of
/// its own (the paper's) or looped over with others in one pass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightSchedule {
    /// Drawn [`LOOP_LIGHTS`] at a time, their 2D maps in one array.
    pub looped: Vec<(Light, ShadowProjection)>,
    /// Drawn one per pass, each after its own shadow pass.
    pub single: Vec<(Light, ShadowProjection)>,
}

/// Plans every light's shadow for a scene in the sphere (`center`, `radius`) and puts it in a
/// pass: per light in the paper's mode; in the single-pass mode looped, except lights whose
/// shadow needs a cube map, which keep passes of their own.
pub fn schedule(lights: &[Light], mode: LightingMode, center: Vec3, radius: f32) -> LightSchedule {
    let planned = lights.iter().map(|l| (*l, plan(l, center, radius)));
    // Auto: one light is cheaper in the paper's pass (measured 0.72x for the loop on the peer
    // scene at 1024², both runs); from two on, the loop (docs/performance.md).
    let mode = match mode {
        LightingMode::Auto if lights.len() <= 1 => LightingMode::PerLight,
        LightingMode::Auto => LightingMode::SinglePass,
        other => other,
    };
    match mode {
        LightingMode::PerLight => LightSchedule {
            looped: Vec::new(),
            single: planned.collect(),
        },
        LightingMode::SinglePass | LightingMode::Auto => {
            let (looped, single) =
                planned.partition(|(_, p)| !matches!(p, ShadowProjection::Cube { .. }));
            LightSchedule { looped, single }
        }
    }
}

/// The per-object draws of `view` over the last frame's G-buffer, for a view drawn after it.
fn object_draws<'a>(
    scene: &'a GpuScene,
    passes: &'a Passes,
    view: &View,
    quad: &'a FullscreenTriangle,
    scissor: bool,
) -> ObjectDraws<'a> {
    ObjectDraws {
        scene,
        gbuffer: &passes.gbuffer.targets,
        view_projection: view.view_projection(),
        view: view.camera.view(),
        quad,
        scissor,
    }
}

/// Checks a frame's settings, camera and lights, and picks its G-buffer layout: past 255
/// objects the stencil cannot tell them apart, and vertex colours reach the lighting only
/// through the G-buffer, so the material layer serves both (it needs no per-object lighting
/// draws); objects' own Phong parameters need those draws.
fn frame_layout(scene: &GpuScene, view: &View) -> Result<GBufferLayout> {
    let s = &view.settings;
    s.validate()?;
    view.camera.validate()?;
    if view.lights.len() > crate::scene::MAX_LIGHTS {
        return Err(Error::Invalid {
            what: "lights",
            message: format!(
                "{} lights: at most {} in a frame",
                view.lights.len(),
                crate::scene::MAX_LIGHTS
            ),
        });
    }
    for l in &view.lights {
        l.validate()?;
    }
    let layout = if scene.needs_material_layer() {
        GBufferLayout::MaterialLayer
    } else {
        s.gbuffer
    };
    if layout == GBufferLayout::MaterialLayer
        && s.shading == crate::scene::Shading::Phong
        && scene.has_phong_parameters()
    {
        return Err(Error::Invalid {
            what: "phong",
            message: "objects' own `phong` parameters need the paper's G-buffer (one lighting \
                      draw per object): use gbuffer = \"paper\" (and at most 255 objects \
                      without vertex colours), or leave the parameters out"
                .into(),
        });
    }
    Ok(layout)
}

/// The renderer: every pass and every program, sharing one GL context.
pub struct Renderer {
    gl: Gl,
    quad: FullscreenTriangle,
    programs: Programs,
    passes: Passes,
    inspect: InspectPass,
    scissor: bool,
    /// With [`Renderer::set_timing`], every frame's pass times (the last frame's).
    timing: Option<PassTimes>,
    /// The last environment precomputed, and what it was precomputed from: the next upload
    /// of the same environment (a dataset's scenes under one sky, every glTF file under the
    /// viewer look's room) shares it instead of precomputing it again.
    last_environment: std::cell::RefCell<Option<(Environment, Rc<GpuEnvironment>)>>,
}

/// A teaching view, rendered: the picture and a one-line caption (e.g. the false colour's range).
pub struct Inspected {
    /// The picture, rows top-down.
    pub image: image::RgbaImage,
    /// What it shows.
    pub caption: String,
}

impl Renderer {
    /// Makes the renderer; each shader program is compiled before the first frame that draws
    /// with it. The context must be current and GL 3.3 core or later.
    pub fn new(gl: Gl) -> Result<Self> {
        Self::with_shaders(gl, &Shaders::builtin())
    }

    /// As [`Renderer::new`], with the given shader sources.
    pub fn with_shaders(gl: Gl, shaders: &Shaders) -> Result<Self> {
        let renderer = Renderer {
            quad: FullscreenTriangle::new(&gl)?,
            programs: Programs::lazy(&gl, shaders),
            passes: Passes::new(&gl)?,
            inspect: InspectPass::new(&gl)?,
            scissor: true,
            timing: None,
            last_environment: std::cell::RefCell::new(None),
            gl,
        };
        gl::check_error(&renderer.gl, "creating the renderer")?;
        Ok(renderer)
    }

    /// Recompiles every pass's programs from `shaders`. All are compiled before any is
    /// replaced: on an error (returned, with the file and line) the last good programs stay.
    pub fn reload_shaders(&mut self, shaders: &Shaders) -> Result<()> {
        self.programs = Programs::recompile(&self.gl, shaders, &self.programs)?;
        // The prefilter may have changed: precompute environments again.
        self.last_environment.replace(None);
        // The replaced programs are freed now; return their memory (see the function).
        gl::release_freed_memory();
        Ok(())
    }

    /// Turns the per-object scissor of the fullscreen passes on or off (on by default; the
    /// output is the same either way, only the time differs — `pbr-gl bench --objects`).
    pub fn set_object_scissor(&mut self, on: bool) {
        self.scissor = on;
    }

    /// Makes the lighting passes draw the bench's floor — the same texture reads and blending,
    /// none of the shading math — instead of the lighting (`pbr-gl bench`).
    pub fn set_floor(&mut self, on: bool) {
        self.passes.lighting.floor = on;
    }

    /// How many shader programs are compiled so far (each is compiled before the first frame
    /// that draws with it), and how many the passes declare.
    pub fn programs_compiled(&self) -> (usize, usize) {
        (self.programs.compiled(), self.programs.len())
    }

    /// The GL handle.
    pub fn gl(&self) -> &Gl {
        &self.gl
    }

    /// Uploads a scene's meshes and maps, and precomputes its environment (on the GPU), or
    /// shares the last one precomputed when it is the same environment.
    /// A camera that sees none of the objects is warned about (the image would be the
    /// background alone).
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene> {
        if !scene.camera_sees_objects() {
            log::warn!(
                "the camera (eye {}, looking at {}) sees none of the scene's {} objects: the image will be the background alone; move the camera or its target",
                scene.camera.eye(),
                scene.camera.target,
                scene.objects.len()
            );
        }
        let mut gpu = GpuScene::new(&self.gl, scene)?;
        if let Some(env) = &scene.environment {
            if let Some((last, shared)) = self.last_environment.borrow().as_ref() {
                if last == env {
                    log::debug!("environment: the same as the last upload's, shared");
                    gpu.environment = Some(shared.clone());
                    return Ok(gpu);
                }
            }
            let start = std::time::Instant::now();
            let precomputed = Rc::new(self.passes.environment.precompute(
                &self.programs,
                &self.quad,
                env,
            )?);
            self.last_environment
                .replace(Some((env.clone(), precomputed.clone())));
            gpu.environment = Some(precomputed);
            if log::log_enabled!(log::Level::Debug) {
                gl::finish(&self.gl); // only to time the GPU's part too
            }
            log::debug!(
                "environment ready (CPU inputs, GPU prefilter and table) in {:.1} ms",
                start.elapsed().as_secs_f64() * 1e3
            );
        }
        Ok(gpu)
    }

    /// Renders one frame into the renderer's targets (nothing is read back, nothing tone-mapped).
    pub fn draw(&mut self, scene: &GpuScene, view: &View) -> Result<()> {
        match self.timing.take() {
            Some(_) => {
                let mut times = PassTimes::default();
                let drawn = self.draw_timed(scene, view, Some(&mut times));
                self.timing = Some(times);
                drawn
            }
            None => self.draw_timed(scene, view, None),
        }
    }

    /// Times every frame's passes from now on (`glFinish` after each: slower), or stops.
    pub fn set_timing(&mut self, on: bool) {
        if on != self.timing.is_some() {
            self.timing = on.then(PassTimes::default);
        }
    }

    /// The last frame's pass times, when timing is on.
    pub fn last_times(&self) -> Option<&PassTimes> {
        self.timing.as_ref()
    }

    /// As [`Renderer::draw`], and with `times`, waits for the GPU (`glFinish`) after each pass
    /// and adds its wall-clock duration there.
    pub fn draw_timed(
        &mut self,
        scene: &GpuScene,
        view: &View,
        times: Option<&mut PassTimes>,
    ) -> Result<()> {
        self.draw_frame(scene, view, times, true)
    }

    /// The frame, with or without the scene's environment (the ambient view leaves it out).
    fn draw_frame(
        &mut self,
        scene: &GpuScene,
        view: &View,
        times: Option<&mut PassTimes>,
        with_environment: bool,
    ) -> Result<()> {
        let s = &view.settings;
        let layout = frame_layout(scene, view)?;
        let environment = scene.environment.as_ref().filter(|_| with_environment);
        let mut clock = Clock::new(&self.gl, times);
        let p = &mut self.passes;
        // Supersampling: every pass at k x k the pixels; the tone-map pass averages them.
        let k = s.aa.factor();
        let generation = p.gbuffer.targets.generation;
        p.gbuffer.resize(s.width * k, s.height * k, layout)?;
        p.lighting.resize(&p.gbuffer.targets)?;
        if p.gbuffer.targets.generation != generation {
            // The old targets' storage is freed now: return it to the system (the viewer's
            // soak, a resize every 100 frames, docs/reliability.md).
            gl::release_freed_memory();
        }
        clock.lap("setup");

        // 1. G-buffer.
        let view_projection = view.view_projection();
        p.gbuffer.draw(&self.programs, scene, &view_projection)?;
        clock.lap(<super::gbuffer::GBufferPass as Pass>::INFO.name);

        let objects = ObjectDraws {
            scene,
            gbuffer: &p.gbuffer.targets,
            view_projection,
            view: view.camera.view(),
            quad: &self.quad,
            scissor: self.scissor,
        };
        // 2. Screen-space ambient occlusion (when on), from the G-buffer.
        p.ssao
            .draw(&self.programs, &objects, &s.ssao, &view.camera)?;
        clock.lap(<super::ssao::SsaoPass as Pass>::INFO.name);

        // 3. The ambient term, then per light: shadow pass, lighting pass (added).
        let target = p.lighting.framebuffer();
        let ssao = p.ssao.result().map(|t| (t, s.ssao.radius));
        // With an environment, its diffuse light replaces the flat ambient term unless the
        // scene keeps both.
        let ambient = match environment {
            Some(env) if !env.keep_ambient => Vec3::ZERO,
            _ => s.ambient,
        };
        p.ambient
            .draw(&self.programs, &objects, target, ssao, ambient, s.ambient)?;
        clock.lap(<super::ambient::AmbientPass as Pass>::INFO.name);
        if let Some(env) = environment {
            let eye = view.camera.eye();
            let part = EnvPart::Light;
            p.environment
                .draw(&self.programs, &objects, target, ssao, env, eye, part)?;
        }
        clock.lap(<super::environment::EnvironmentPass as Pass>::INFO.name);
        draw_lights(
            &self.programs,
            &mut p.shadow,
            &p.lighting,
            &objects,
            view,
            &mut clock,
        )?;
        // 4. Emitted light, on top.
        p.emissive.draw(
            &self.programs,
            scene,
            p.lighting.framebuffer(),
            &view_projection,
        )?;
        clock.lap(<super::emissive::EmissivePass as Pass>::INFO.name);
        gl::check_error(&self.gl, "drawing the frame")
    }

    /// The final pass alone, into its 8-bit target, then FXAA when it is on (for timing;
    /// `render` also reads back).
    pub fn tonemap(&mut self, settings: &RenderSettings) -> Result<&Framebuffer> {
        let p = &mut self.passes;
        p.tonemap
            .draw(&self.programs, &p.lighting.luminance, settings, &self.quad)?;
        if settings.aa != crate::scene::Antialiasing::Fxaa {
            return Ok(p.tonemap.framebuffer().expect("drawn above"));
        }
        let image = p.tonemap.color().expect("drawn above");
        let srgb = settings.gamma == crate::scene::Gamma::Srgb;
        p.fxaa.draw(&self.programs, image, srgb, &self.quad)
    }

    /// Renders one frame and reads back only the 8-bit image (no float luminance read-back:
    /// what a screenshot needs).
    pub fn render_image(&mut self, scene: &GpuScene, view: &View) -> Result<image::RgbaImage> {
        let start = std::time::Instant::now();
        if log::log_enabled!(log::Level::Debug) && self.timing.is_none() {
            // The start-up breakdown (docs/performance.md): each pass waited for.
            let mut times = PassTimes::default();
            self.draw_timed(scene, view, Some(&mut times))?;
            let passes: Vec<String> = times
                .iter()
                .filter(|(_, t)| *t > 0.5e-3)
                .map(|(n, t)| format!("{n} {:.1}", t * 1e3))
                .collect();
            log::debug!("frame's passes (ms): {}", passes.join(", "));
        } else {
            self.draw(scene, view)?;
        }
        let s = &view.settings;
        let drawn = start.elapsed();
        let fb = self.tonemap(s)?;
        let image = read_rgba8(fb, s.width, s.height);
        gl::check_error(&self.gl, "reading the frame back")?;
        log::debug!(
            "frame {:.1} ms, tone map and 8-bit read back {:.1} ms",
            drawn.as_secs_f64() * 1e3,
            (start.elapsed() - drawn).as_secs_f64() * 1e3
        );
        Ok(image)
    }

    /// Renders one frame and reads back the 8-bit image and the luminance buffer.
    pub fn render(&mut self, scene: &GpuScene, view: &View) -> Result<Frame> {
        let start = std::time::Instant::now();
        self.draw(scene, view)?;
        let s = &view.settings;
        if log::log_enabled!(log::Level::Debug) {
            gl::finish(&self.gl); // only to split the frame's time from the read-back's
        }
        let drawn = start.elapsed();
        let luminance = self.read_luminance_resolved(s);
        let read = start.elapsed();
        // 5. Tone map.
        let fb = self.tonemap(s)?;
        let image = read_rgba8(fb, s.width, s.height);
        gl::check_error(&self.gl, "reading the frame back")?;
        log::debug!(
            "frame {:.1} ms, luminance read back {:.1} ms, tone map and 8-bit read back {:.1} ms",
            drawn.as_secs_f64() * 1e3,
            (read - drawn).as_secs_f64() * 1e3,
            (start.elapsed() - read).as_secs_f64() * 1e3
        );
        Ok(Frame { image, luminance })
    }

    /// Renders one of the teaching views ([`Inspect`]) of `view` and reads it back.
    pub fn inspect(&mut self, scene: &GpuScene, view: &View, what: Inspect) -> Result<Inspected> {
        let (w, h) = (view.settings.width, view.settings.height);
        let (fb, caption, range) = self.present(scene, view, what)?;
        let mut image = read_rgba8(fb, w, h);
        if let Some(range) = range {
            super::legend::label(&mut image, range);
        }
        Ok(Inspected { image, caption })
    }

    /// Renders the teaching view `what` (or the final image) into a framebuffer of the view's
    /// size, for a window to show or a caller to read back. Returns it, a caption, and for the
    /// false-colour view its log10 range.
    pub fn present(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let k = what.light;
        let light = view.lights.get(k).copied().ok_or_else(|| Error::Invalid {
            what: "light",
            message: format!(
                "light {k} does not exist: this view has {} light(s), numbered from 0",
                view.lights.len()
            ),
        });
        let show = what.desc().show;
        // The teaching views show the buffers as they are: supersampling only for the images.
        let mut plain = view.clone();
        if !matches!(show, Show::Final | Show::LightAlone | Show::AmbientAlone) {
            plain.settings.aa = crate::scene::Antialiasing::None;
        }
        let view = &plain;
        let s = view.settings;
        match show {
            Show::Final => {
                self.draw(scene, view)?;
                let caption = format!("final image, {} light(s)", view.lights.len());
                Ok((self.tonemap(&s)?, caption, None))
            }
            Show::LightAlone => {
                let mut alone = View {
                    lights: vec![light?],
                    ..view.clone()
                };
                alone.settings.ambient = Vec3::ZERO;
                self.draw_frame(scene, &alone, None, false)?;
                let caption = format!("light {k} alone (no ambient), tone-mapped");
                Ok((self.tonemap(&s)?, caption, None))
            }
            Show::AmbientAlone => {
                let bare = View {
                    lights: Vec::new(),
                    ..view.clone()
                };
                self.draw_frame(scene, &bare, None, false)?;
                let caption =
                    "the ambient term alone (no lights, no environment), tone-mapped".to_string();
                Ok((self.tonemap(&s)?, caption, None))
            }
            Show::Environment(part) => self.present_environment(scene, view, what, part),
            Show::Luminance => {
                self.draw(scene, view)?;
                let range = luminance_range(&self.read_luminance(s.width, s.height));
                let caption = format!(
                    "luminance (Rec. 709 Y), log colour scale from {:.3e} (blue) to {:.3e} (red)",
                    10f32.powf(range.x),
                    10f32.powf(range.y)
                );
                let fb = self.draw_view(scene, view, show, |passes| {
                    Ok(Source::Luminance(&passes.lighting.luminance, range))
                })?;
                Ok((fb, caption, Some(range)))
            }
            Show::ShadowMap => self.present_shadow(scene, view, k, light?),
            Show::Term(term) => self.present_term(scene, view, what, light?, term),
            Show::Surface(_) => {
                // The G-buffer and material views read the paper's layout (uv in layer b).
                let mut bare = View {
                    lights: Vec::new(),
                    ..view.clone()
                };
                bare.settings.gbuffer = GBufferLayout::Paper;
                self.draw(scene, &bare)?;
                let caption = format!("{} (G-buffer / materials as sampled)", what.name());
                let fb = self.draw_view(scene, &bare, show, |_| Ok(Source::Surface))?;
                Ok((fb, caption, None))
            }
            Show::Grey(output) => {
                self.draw(scene, view)?;
                let caption = format!("{}: {}", what.name(), what.desc().about);
                let fb = self.draw_view(scene, view, show, |passes| {
                    passes
                        .output(output)
                        .map(Source::Grey)
                        .ok_or_else(|| Error::Invalid {
                            what: "view",
                            message: format!(
                            "the {} view shows a buffer this frame did not make: turn its pass on \
                             (for ao: `--ssao`, or `ssao = true` under [render])",
                            what.name()
                        ),
                        })
                })?;
                Ok((fb, caption, None))
            }
        }
    }

    /// A BRDF term view: the frame's G-buffer, then light k's term over the luminance buffer,
    /// shown as it is (unit-range terms) or in false colour with a legend.
    fn present_term(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        light: Light,
        term: i32,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let s = view.settings;
        self.draw(scene, view)?;
        let passes = &self.passes;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        let packed = pack_light(&light, LightShadow::None, 1, &s.shadow);
        let lighting = &passes.lighting;
        lighting
            .framebuffer()
            .clear(&[crate::gl::Clear::Color(0, [0.0; 4])]);
        lighting.draw_term(&self.programs, &objects, view.camera.eye(), &packed, term)?;
        let about = what
            .desc()
            .about
            .replace("light K", &format!("light {}", what.light));
        if matches!(term, 2 | 3 | 4 | 7) {
            // As it is: linear, no gamma, one byte step = 1/255.
            let mut plain = s;
            plain.tonemap = crate::scene::ToneMapper::Linear;
            plain.exposure = 1.0;
            plain.gamma = crate::scene::Gamma::Power(1.0);
            plain.aa = crate::scene::Antialiasing::None;
            return Ok((self.tonemap(&plain)?, about, None));
        }
        let range = luminance_range(&self.read_luminance(s.width, s.height));
        let caption = format!(
            "{about}: from {:.3e} (blue) to {:.3e} (red)",
            10f32.powf(range.x),
            10f32.powf(range.y)
        );
        let fb = self.draw_view(scene, view, Show::Luminance, |passes| {
            Ok(Source::Luminance(&passes.lighting.luminance, range))
        })?;
        Ok((fb, caption, Some(range)))
    }

    /// An environment view: the frame's G-buffer, then only `part` of the environment's light
    /// in the luminance buffer, tone-mapped.
    fn present_environment(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        part: EnvPart,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let Some(env) = &scene.environment else {
            return Err(Error::Invalid {
                what: "view",
                message: format!(
                    "the {} view shows the environment, and this scene has none: add \
                     [environment] to the scene or `--environment studio`",
                    what.name()
                ),
            });
        };
        let bare = View {
            lights: Vec::new(),
            ..view.clone()
        };
        self.draw(scene, &bare)?;
        let passes = &self.passes;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        let target = passes.lighting.framebuffer();
        target.clear(&[crate::gl::Clear::Color(0, [0.0, 0.0, 0.0, 1.0])]);
        let ssao = passes.ssao.result().map(|t| (t, view.settings.ssao.radius));
        let eye = view.camera.eye();
        passes
            .environment
            .draw(&self.programs, &objects, target, ssao, env, eye, part)?;
        let caption = format!("{}: {}", what.name(), what.desc().about);
        Ok((self.tonemap(&view.settings)?, caption, None))
    }

    fn present_shadow(
        &mut self,
        scene: &GpuScene,
        view: &View,
        k: usize,
        light: Light,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let projection = plan(&light, scene.center, scene.radius);
        let (near, far) = match projection {
            ShadowProjection::Map { near, far, .. } => (near, far),
            ShadowProjection::None => {
                return Err(Error::Invalid {
                    what: "view",
                    message: format!("light {k} casts no shadow (shadow = false)"),
                })
            }
            ShadowProjection::Cube { .. } => {
                return Err(Error::Invalid {
                    what: "view",
                    message: format!(
                        "light {k} uses a cube shadow map; the shadow view shows 2D maps"
                    ),
                })
            }
        };
        let mut bare = View {
            lights: Vec::new(),
            ..view.clone()
        };
        bare.settings.gbuffer = GBufferLayout::Paper;
        self.draw(scene, &bare)?;
        let s = &view.settings;
        let size = light.shadow_map_size.unwrap_or(s.shadow.map_size);
        self.passes
            .shadow
            .draw(&self.programs, scene, &projection, size, &s.shadow)?;
        let caption = format!(
            "shadow map of light {k}: distance from the light, near {near:.2} = white, far {far:.2} = black"
        );
        let near_far = Vec2::new(near, far);
        let fb = self.draw_view(scene, &bare, Show::ShadowMap, |passes| {
            let map = passes.shadow.map_ref(size).expect("drawn above");
            Ok(Source::Shadow(map, near_far))
        })?;
        Ok((fb, caption, None))
    }

    /// Draws a view with the inspect pass, from the source `source` picks among the frame's
    /// passes (drawn already).
    fn draw_view<'a>(
        &'a mut self,
        scene: &GpuScene,
        view: &View,
        show: Show,
        source: impl FnOnce(&'a Passes) -> Result<Source<'a>>,
    ) -> Result<&'a Framebuffer> {
        let passes = &self.passes;
        let source = source(passes)?;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        self.inspect.draw(&self.programs, show, &objects, source)
    }

    /// The luminance buffer at the image's size: with supersampling, each pixel the mean of
    /// its k x k samples.
    fn read_luminance_resolved(&self, s: &RenderSettings) -> image::Rgba32FImage {
        let k = s.aa.factor();
        let full = self.read_luminance(s.width * k, s.height * k);
        if k == 1 {
            return full;
        }
        let n = (k * k) as f32;
        image::Rgba32FImage::from_fn(s.width, s.height, |x, y| {
            let mut sum = [0f32; 4];
            for j in 0..k {
                for i in 0..k {
                    let p = full.get_pixel(x * k + i, y * k + j);
                    for c in 0..4 {
                        sum[c] += p[c];
                    }
                }
            }
            image::Rgba(sum.map(|v| v / n))
        })
    }

    /// The luminance buffer as the last pass left it, at `w` x `h` (the frame's own size
    /// without supersampling), rows top-down: after a BRDF term view, that term's values.
    pub fn read_luminance(&self, w: u32, h: u32) -> image::Rgba32FImage {
        let mut luminance = vec![0f32; (w * h * 4) as usize];
        self.passes.lighting.framebuffer().read(
            0,
            glow::RGBA,
            glow::FLOAT,
            bytemuck::cast_slice_mut(&mut luminance),
        );
        image::Rgba32FImage::from_raw(w, h, gl::flip_rows(&luminance, w as usize * 4))
            .expect("sized")
    }

    /// Reads back the one-channel output `name` of the last frame (e.g. `"ao"`, the SSAO
    /// buffer), rows top-down, if a pass made it.
    pub fn read_output(
        &self,
        name: &str,
    ) -> Option<image::ImageBuffer<image::Luma<f32>, Vec<f32>>> {
        let t = self.passes.output(name)?;
        let (w, h) = (t.width(), t.height());
        let v = t.read_f32(glow::RED, 1);
        image::ImageBuffer::from_raw(w, h, gl::flip_rows(&v, w as usize))
    }

    /// Reads back the G-buffer's two layers (rows top-down), for tests and teaching views.
    pub fn read_gbuffer(&self) -> (image::Rgba32FImage, image::Rgba32FImage) {
        let fb = self.passes.gbuffer.targets.framebuffer();
        let (w, h) = (fb.width(), fb.height());
        let read = |i| {
            let mut v = vec![0f32; (w * h * 4) as usize];
            fb.read(i, glow::RGBA, glow::FLOAT, bytemuck::cast_slice_mut(&mut v));
            image::Rgba32FImage::from_raw(w, h, gl::flip_rows(&v, w as usize * 4)).expect("sized")
        };
        (read(0), read(1))
    }
}

/// Per light: its shadow pass, then its lighting pass (added); in the single-pass mode, the
/// shadow maps of up to [`LOOP_LIGHTS`] lights, then one lighting pass for all of them.
fn draw_lights(
    programs: &Programs,
    shadow: &mut ShadowPass,
    lighting: &LightingPass,
    objects: &ObjectDraws,
    view: &View,
    clock: &mut Clock,
) -> Result<()> {
    let s = &view.settings;
    let scene = objects.scene;
    let eye = view.camera.eye();
    let plan = schedule(&view.lights, s.lighting, scene.center, scene.radius);
    if !plan.looped.is_empty() {
        // One map size for the whole array: the largest any of these lights asks for.
        let size = plan
            .looped
            .iter()
            .map(|(l, _)| l.shadow_map_size.unwrap_or(s.shadow.map_size))
            .max()
            .unwrap_or(s.shadow.map_size);
        let layers = plan
            .looped
            .iter()
            .filter(|(_, p)| matches!(p, ShadowProjection::Map { .. }))
            .count();
        shadow.array(size, layers.min(LOOP_LIGHTS) as u32)?;
        for batch in plan.looped.chunks(LOOP_LIGHTS) {
            let mut packed = Vec::with_capacity(batch.len());
            let mut layer = 0;
            for (light, projection) in batch {
                let sh = match *projection {
                    ShadowProjection::Map {
                        view_projection, ..
                    } => {
                        shadow.draw_layer(programs, scene, &view_projection, layer, &s.shadow)?;
                        layer += 1;
                        LightShadow::Layer {
                            layer: layer as u32 - 1,
                            view_projection,
                        }
                    }
                    _ => LightShadow::None,
                };
                packed.push(pack_light(light, sh, size, &s.shadow));
            }
            clock.lap(<ShadowPass as Pass>::INFO.name);
            let maps = ShadowMaps {
                array: shadow.array_ref(),
                cube: None,
            };
            lighting.draw(programs, objects, eye, &packed, maps, s)?;
            clock.lap(<LightingPass as Pass>::INFO.name);
        }
    }
    for (light, projection) in &plan.single {
        let size = light.shadow_map_size.unwrap_or(s.shadow.map_size);
        let map = shadow.draw(programs, scene, projection, size, &s.shadow)?;
        clock.lap(<ShadowPass as Pass>::INFO.name);
        let (sh, maps) = match (map, *projection) {
            (
                ShadowMap::Layer(t, layer),
                ShadowProjection::Map {
                    view_projection, ..
                },
            ) => (
                LightShadow::Layer {
                    layer,
                    view_projection,
                },
                ShadowMaps {
                    array: Some(t),
                    cube: None,
                },
            ),
            (ShadowMap::Cube(t), ShadowProjection::Cube { far, .. }) => (
                LightShadow::Cube { far },
                ShadowMaps {
                    array: None,
                    cube: Some(t),
                },
            ),
            _ => (LightShadow::None, ShadowMaps::default()),
        };
        let packed = [pack_light(light, sh, size, &s.shadow)];
        lighting.draw(programs, objects, eye, &packed, maps, s)?;
        clock.lap(<LightingPass as Pass>::INFO.name);
    }
    Ok(())
}

fn read_rgba8(fb: &Framebuffer, w: u32, h: u32) -> image::RgbaImage {
    let mut pixels = vec![0u8; (w * h * 4) as usize];
    fb.read(0, glow::RGBA, glow::UNSIGNED_BYTE, &mut pixels);
    image::RgbaImage::from_raw(w, h, gl::flip_rows(&pixels, w as usize * 4)).expect("sized")
}

/// The log10 range of the Rec. 709 luminance over the pixels that have any: the 1st and 99th
/// percentiles, so a few extreme pixels do not wash out the scale.
pub fn luminance_range(lum: &image::Rgba32FImage) -> Vec2 {
    let mut logs: Vec<f32> = lum
        .pixels()
        .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
        .filter(|y| *y > 0.0 && y.is_finite())
        .map(f32::log10)
        .collect();
    if logs.is_empty() {
        return Vec2::new(-1.0, 0.0);
    }
    logs.sort_by(f32::total_cmp);
    let at = |q: f32| logs[((logs.len() - 1) as f32 * q).round() as usize];
    let (lo, hi) = (at(0.01), at(0.99));
    Vec2::new(lo, if hi > lo { hi } else { lo + 1.0 })
}
