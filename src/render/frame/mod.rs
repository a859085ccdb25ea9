//! One frame, start to end. This is the only place that knows the order of the passes: the
//! sequence is [`Renderer::draw_frame`] and the post chain [`Renderer::tonemap`]; the lights'
//! schedule is in `lights.rs`, the fused and forward frames in `fused.rs`, the teaching views'
//! presentation in `present.rs`, read-back in `readback.rs`, the pass timings in `timing.rs`.

mod fused;
mod lights;
mod present;
mod readback;
mod timing;

use super::ssao::SsaoSettings;
pub use fused::FORWARD_LIGHTS;
use fused::{forwardable, fused_frame};
use lights::{draw_lights, Into};
pub use present::{luminance_range, Inspected};
use readback::read_rgba8;
use timing::Clock;
pub use timing::PassTimes;

use super::gpu_scene::GpuEnvironment;
use super::inspect::InspectPass;
use super::shared::{EnvPart, Holds, ObjectDraws, Post};
use super::{GpuScene, Pass, Passes, Programs, Shaders};
use crate::cache::Cache;
use crate::error::{Error, Result};
use crate::gl::{self, Framebuffer, FullscreenTriangle, Gl};
use crate::render::lighting::Ambient;
use crate::scene::environment::Environment;
use crate::scene::{Camera, GBufferLayout, Light, RenderSettings, Scene};
use glam::{Mat4, Vec3};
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
            settings: scene.render.clone(),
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

/// Checks a frame's settings, camera and lights, and picks its G-buffer layout: past 255
/// objects the stencil cannot tell them apart, and vertex colours reach the lighting only
/// through the G-buffer, so the material layer serves both (it needs no per-object lighting
/// draws); objects' own Phong parameters need those draws.
pub(super) fn frame_layout(scene: &GpuScene, view: &View) -> Result<GBufferLayout> {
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

/// Sizes the G-buffer and the luminance buffer for the frame: k x k the pixels with
/// supersampling (the tone-map pass averages them); a multisampled forward frame's are the
/// image's size (its samples are in a target of their own).
fn fit_targets(
    p: &mut Passes,
    s: &RenderSettings,
    layout: GBufferLayout,
    forward: bool,
) -> Result<()> {
    let k = match forward && s.aa.multisamples() > 1 {
        true => 1,
        false => s.aa.factor(),
    };
    let generation = p.gbuffer.targets.generation;
    p.gbuffer.resize(s.width * k, s.height * k, layout)?;
    p.lighting.resize(&p.gbuffer.targets)?;
    if p.gbuffer.targets.generation != generation {
        // The old targets' storage is freed now: return it to the system (the viewer's soak,
        // a resize every 100 frames, docs/reliability.md).
        gl::release_freed_memory();
    }
    Ok(())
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
    /// Where precomputed environments are kept between processes ([`Cache::from_env`]).
    cache: Cache,
    /// Frames drawn for an 8-bit image alone may be fused (on by default).
    fuse: bool,
    /// The last frame was fused: its image is in the fused target, there is no luminance.
    fused_frame: bool,
    /// The last fused frame's image was resolved into the tone-map pass's target already.
    fused_resolved: bool,
    /// Fused frames of few lights may be drawn forward (on by default).
    forward: bool,
    /// The last frame was drawn forward: there is no G-buffer either.
    forward_frame: bool,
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
            cache: Cache::from_env(),
            fuse: true,
            fused_frame: false,
            fused_resolved: false,
            forward: true,
            forward_frame: false,
            gl,
        };
        gl::check_error(&renderer.gl, "creating the renderer")?;
        Ok(renderer)
    }

    /// Recompiles every pass's programs from `shaders`. All are compiled before any is
    /// replaced: on an error (returned, with the file and line) the last good programs stay.
    pub fn reload_shaders(&mut self, shaders: &Shaders) -> Result<()> {
        self.programs = Programs::recompile(&self.gl, shaders, &self.programs)?;
        // The shadow programs may have changed: draw every map again.
        self.passes.shadow.forget();
        // The prefilter may have changed: precompute environments again.
        self.last_environment.replace(None);
        // The replaced programs are freed now; return their memory (see the function).
        gl::release_freed_memory();
        Ok(())
    }

    /// Keeps precomputed environments in `cache` (by default the one the environment names,
    /// [`Cache::from_env`]; [`Cache::off`] computes each).
    pub fn set_cache(&mut self, cache: Cache) {
        self.cache = cache;
    }

    /// Turns the per-object scissor of the fullscreen passes on or off (on by default; the
    /// output is the same either way, only the time differs — `pbr-gl bench --objects`).
    pub fn set_object_scissor(&mut self, on: bool) {
        self.scissor = on;
    }

    /// Turns the reuse of shadow maps on or off (on by default): a light whose map would come
    /// out the same as the one it holds — the same light, the same objects
    /// ([`GpuScene::generation`]), the same settings — is not drawn again. Off, every frame
    /// draws every map (`pbr-gl bench` measures both).
    pub fn set_shadow_reuse(&mut self, on: bool) {
        self.passes.shadow.reuse = on;
        self.passes.shadow.forget();
    }

    /// How many shadow maps (cube faces counted as one each light) were drawn so far.
    pub fn shadow_maps_drawn(&self) -> u64 {
        self.passes.shadow.drawn
    }

    /// Lets a frame drawn for its 8-bit image alone ([`Renderer::render_image`],
    /// [`Renderer::draw_for_image`]) be fused (on by default): when nothing reads the
    /// luminance — no emission, no post pass in HDR, PBR shading, the lights in one lighting
    /// pass — the ambient term, the environment's light, the lights, the tone map and gamma
    /// are one draw into the 8-bit target (supersampled: into its samples, which the tone-map
    /// pass averages), with the same bytes (`tests/fused.rs`).
    pub fn set_fused(&mut self, on: bool) {
        self.fuse = on;
    }

    /// Whether the last frame drawn was fused.
    pub fn last_frame_fused(&self) -> bool {
        self.fused_frame
    }

    /// Lets a fused frame of at most [`FORWARD_LIGHTS`] lights, with `lighting = "auto"` and
    /// no SSAO, be drawn forward (on by default): the fused frame's one draw made from each
    /// object's own triangles, depth-tested, and no G-buffer drawn at all — the same bytes
    /// but where a texture's mip level comes out otherwise (`tests/forward.rs`).
    pub fn set_forward(&mut self, on: bool) {
        self.forward = on;
    }

    /// Whether the last frame drawn was drawn forward.
    pub fn last_frame_forward(&self) -> bool {
        self.forward_frame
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
            gpu.environment = Some(self.precomputed(env)?);
        }
        Ok(gpu)
    }

    /// Brings `gpu`, an upload of `old`, up to date with `new`, uploading only the objects
    /// whose mesh or material changed and moving the rest ([`GpuScene::update`]), and the
    /// environment only when it changed. On an error `gpu` is left as it was.
    pub fn update(&self, gpu: &mut GpuScene, old: &Scene, new: &Scene) -> Result<()> {
        let environment = match &new.environment {
            Some(env) if old.environment.as_ref() != Some(env) || gpu.environment.is_none() => {
                Some(self.precomputed(env)?)
            }
            Some(_) => gpu.environment.clone(),
            None => None,
        };
        gpu.update(&self.gl, old, new)?;
        gpu.environment = environment;
        Ok(())
    }

    /// `env` precomputed on the GPU, or the last one precomputed when it is the same.
    fn precomputed(&self, env: &Environment) -> Result<Rc<GpuEnvironment>> {
        if let Some((last, shared)) = self.last_environment.borrow().as_ref() {
            if last == env {
                log::debug!("environment: the same as the last upload's, shared");
                return Ok(shared.clone());
            }
        }
        let start = std::time::Instant::now();
        let precomputed = Rc::new(self.passes.environment.precompute(
            &self.programs,
            &self.quad,
            env,
            &self.cache,
        )?);
        self.last_environment
            .replace(Some((env.clone(), precomputed.clone())));
        if log::log_enabled!(log::Level::Debug) {
            gl::finish(&self.gl); // only to time the GPU's part too
        }
        log::debug!(
            "environment ready (CPU inputs, GPU prefilter and table) in {:.1} ms",
            start.elapsed().as_secs_f64() * 1e3
        );
        Ok(precomputed)
    }

    /// Renders one frame into the renderer's targets (nothing is read back, nothing tone-mapped).
    pub fn draw(&mut self, scene: &GpuScene, view: &View) -> Result<()> {
        self.draw_keeping_times(scene, view, false)
    }

    /// [`Renderer::draw`] (or, `for_image`, [`Renderer::draw_for_image`]), keeping the
    /// frame's pass times when timing is on.
    fn draw_keeping_times(&mut self, scene: &GpuScene, view: &View, for_image: bool) -> Result<()> {
        let draw = |r: &mut Self, times: Option<&mut PassTimes>| match for_image {
            true => r.draw_for_image(scene, view, times),
            false => r.draw_timed(scene, view, times),
        };
        match self.timing.take() {
            Some(_) => {
                let mut times = PassTimes::default();
                let drawn = draw(self, Some(&mut times));
                self.timing = Some(times);
                drawn
            }
            None => draw(self, None),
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
        self.draw_frame(scene, view, times, true, false)
    }

    /// As [`Renderer::draw_timed`] for a frame whose 8-bit image alone is wanted
    /// ([`Renderer::tonemap`] next): fused when it can be ([`Renderer::set_fused`]), and then
    /// without a luminance buffer.
    pub fn draw_for_image(
        &mut self,
        scene: &GpuScene,
        view: &View,
        times: Option<&mut PassTimes>,
    ) -> Result<()> {
        let fuse = self.fuse && fused::fusable(scene, view, self.passes.lighting.floor);
        self.draw_frame(scene, view, times, true, fuse)
    }

    /// The frame, with or without the scene's environment (the ambient view leaves it out),
    /// fused or not.
    fn draw_frame(
        &mut self,
        scene: &GpuScene,
        view: &View,
        times: Option<&mut PassTimes>,
        with_environment: bool,
        fused: bool,
    ) -> Result<()> {
        let s = &view.settings;
        let layout = frame_layout(scene, view)?;
        let environment = scene.environment.as_ref().filter(|_| with_environment);
        self.fused_frame = fused;
        self.fused_resolved = false;
        let forward = fused && self.forward && forwardable(view);
        self.forward_frame = forward;
        let mut clock = Clock::new(&self.gl, times);
        let p = &mut self.passes;
        fit_targets(p, s, layout, forward)?;
        clock.lap("setup");

        // 1. G-buffer (none in a forward frame).
        let view_projection = view.view_projection();
        if !forward {
            p.gbuffer
                .draw(&self.programs, scene, &view_projection, view.camera.eye())?;
        }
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
        let ssao_settings = s.pass::<SsaoSettings>();
        p.ssao
            .draw(&self.programs, &objects, &ssao_settings, &view.camera)?;
        clock.lap(<super::ssao::SsaoPass as Pass>::INFO.name);

        let ssao = p.ssao.result().map(|t| (t, ssao_settings.radius));
        // With an environment, its diffuse light replaces the flat ambient term unless the
        // scene keeps both.
        let ambient = match environment {
            Some(env) if !env.keep_ambient => Vec3::ZERO,
            _ => s.ambient,
        };
        if fused {
            let post = Post {
                programs: &self.programs,
                quad: &self.quad,
                settings: s,
            };
            let lit = Ambient {
                flat: ambient,
                environment: environment.map(|e| &**e),
                ssao,
            };
            let passes = (
                &mut p.shadow,
                &mut p.lighting,
                &mut p.tonemap,
                &p.environment,
            );
            let frame = (&objects, view, &mut clock);
            self.fused_resolved = fused_frame(&post, passes, frame, lit, forward)?;
            return gl::check_error(&self.gl, "drawing the fused frame");
        }
        // 3. The ambient term, then per light: shadow pass, lighting pass (added).
        let target = p.lighting.framebuffer();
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
            Into::Luminance,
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
        let post = Post {
            programs: &self.programs,
            quad: &self.quad,
            settings,
        };
        let p = &mut self.passes;
        if self.fused_frame {
            // The fused frame drew its 8-bit image already (or its samples, resolved now);
            // the 8-bit part of the chain runs.
            // Its last draws were stencil- and depth-tested; what follows (the resolve, FXAA,
            // a window's panel) starts from the state the separate passes leave.
            gl::DrawState::default().apply(&self.gl);
            let ldr = match (self.fused_resolved, p.lighting.fused()) {
                (true, _) => p.tonemap.target(),
                (false, Some(t)) if t.holds() != Holds::Image => Some(p.tonemap.resolve(&post, t)?),
                (false, t) => t,
            }
            .expect("a fused frame made its target");
            let ldr = p.fxaa.draw(&post, ldr)?;
            return Ok(&ldr.framebuffer);
        }
        // The post chain: each pass takes the image before it and gives its own (the same one
        // when it is off), in HDR up to the tone map, in 8 bits after.
        let hdr = &p.lighting.luminance;
        let hdr = p.bloom.draw(&post, hdr)?;
        let ldr = p.tonemap.draw(&post, hdr)?;
        let ldr = p.fxaa.draw(&post, ldr)?;
        Ok(&ldr.framebuffer)
    }

    /// Renders one frame and reads back only the 8-bit image (no float luminance read-back:
    /// what a screenshot needs), fused when it can be ([`Renderer::set_fused`]).
    pub fn render_image(&mut self, scene: &GpuScene, view: &View) -> Result<image::RgbaImage> {
        let start = std::time::Instant::now();
        if log::log_enabled!(log::Level::Debug) && self.timing.is_none() {
            // The start-up breakdown (docs/performance.md): each pass waited for.
            let mut times = PassTimes::default();
            self.draw_for_image(scene, view, Some(&mut times))?;
            let passes: Vec<String> = times
                .iter()
                .filter(|(_, t)| *t > 0.5e-3)
                .map(|(n, t)| format!("{n} {:.1}", t * 1e3))
                .collect();
            log::debug!("frame's passes (ms): {}", passes.join(", "));
        } else {
            self.draw_keeping_times(scene, view, true)?;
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
}
