//! Light from an environment (beyond the paper): one more additive pass into the luminance
//! buffer, after the ambient term and before the lights — the environment's diffuse
//! (the irradiance map), specular (split sum over the prefiltered chain) and its sun on every
//! object's pixels, then the map as the background where no object is.
//!
//! Precomputed once per environment when the scene is uploaded ([`EnvironmentPass::precompute`]):
//! on the CPU the inputs (the map at a power-of-two width and its mip chain, the irradiance map
//! convolved from every texel), on the GPU the prefiltered chain and the split-sum table
//! (stages 1 and 2 of environment.frag; `scene::environment` is their CPU mirror, which the
//! tests compare).

use super::env_maps::{cache_key, lut_desc, Precomputed, CACHE_KIND};
use super::gpu_scene::{GpuEnvironment, GpuSun};
use super::shared::{
    background_upsampling, gamma_power, operator, view_rays, EnvPart, Holds, ObjectDraws, Post,
    Target, GAMMA_POWER, NO_SAMPLES, OPERATOR,
};
use super::{Define, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::cache::Cache;
use crate::error::Result;
use crate::gl::Program;
use crate::gl::{
    self, Blend, DrawState, Framebuffer, FullscreenTriangle, Gl, StencilTest, Texture,
    UniformBuffer,
};
use crate::scene::environment::{
    into_environment, level_alpha, level_widths, prefilter_table, EnvBackground, EnvImage,
    Environment, BLUR_ROUGHNESS, LUT_SAMPLES, LUT_SIDE, MAX_PREFILTER_SAMPLES,
};
use glam::{Vec2, Vec3};
use std::rc::Rc;

/// Equirectangular levels (a mip chain, or one map) as one RGB16F texture, each texel divided
/// by `scale`.
fn upload_levels(gl: &Gl, levels: &[EnvImage], scale: f32) -> Result<Texture> {
    let data: Vec<Vec<f32>> = levels
        .iter()
        .map(|l| l.texels.iter().flatten().map(|c| c / scale).collect())
        .collect();
    let slices: Vec<Option<&[f32]>> = data.iter().map(|d| Some(d.as_slice())).collect();
    Texture::new_float_levels(
        gl,
        glow::RGB16F,
        glow::RGB,
        levels[0].width,
        levels[0].height,
        &slices,
    )
}

/// The environment pass (it draws into the lighting pass's luminance buffer).
pub struct EnvironmentPass {
    gl: Gl,
    /// A blurred background drawn at a lower resolution for the multisampled resolve.
    coarse: std::cell::RefCell<Option<Target>>,
}

impl Pass for EnvironmentPass {
    const INFO: PassInfo = PassInfo {
        name: "environment",
        about: "light from an environment map: convolved irradiance and split-sum specular, added",
        timed: true,
        programs: &[&LIGHT, &BACKGROUND, &BACKGROUND_RESOLVE, &PREFILTER, &LUT],
        views: &[
            ViewDesc {
                name: "environment",
                about: "the environment map itself (unblurred) over the whole frame, tone-mapped",
                show: Show::Environment(EnvPart::Map),
            },
            ViewDesc {
                name: "irradiance",
                about: "the environment's irradiance E(n) / π: a white matte surface's radiance, tone-mapped",
                show: Show::Environment(EnvPart::Irradiance),
            },
            ViewDesc {
                name: "ibl",
                about: "the environment's light alone (diffuse + specular, and the background), tone-mapped",
                show: Show::Environment(EnvPart::Light),
            },
        ],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(EnvironmentPass {
            gl: gl.clone(),
            coarse: Default::default(),
        })
    }
}

/// Stage 0 of environment.frag: the light (`MODE 0`), the background (1) or the irradiance
/// (2), with or without SSAO, with or without a sun.
static LIGHT: Shader = Shader::fullscreen("environment", "environment.frag")
    .fixed(&["STAGE 0"])
    .varying(&[
        super::shared::SSAO,
        Define {
            name: "MODE",
            values: &[0, 1, 2],
        },
        SUN,
        super::shared::MATERIAL,
    ]);
/// Whether a sun is lit (and its disc drawn); whether the background reads the sharp map.
const SUN: Define = Define::flag("SUN");
const SHARP: Define = Define::flag("SHARP");
/// The fused and forward frames' background: stage 0's `MODE 1`, tone-mapped (`OPERATOR`) and
/// gamma-encoded (`FUSED 1`), with or without a sun's disc, with or without the sharp map's
/// read (`SHARP 0`: a blurred background past the first prefiltered level's roughness, where
/// the mix with the map is the chain alone).
static BACKGROUND: Shader = Shader::fullscreen("environment_background", "environment.frag")
    .fixed(&["STAGE 0", "MODE 1", "FUSED 1"])
    .varying(&[OPERATOR, SUN, SHARP, GAMMA_POWER, NO_SAMPLES, NOT_UPSAMPLED]);
/// [`BACKGROUND`]'s `UPSAMPLED`: it computes its background itself.
const NOT_UPSAMPLED: Define = Define {
    name: "UPSAMPLED",
    values: &[0],
};
/// The multisampled fused frame's resolve with the background (`SAMPLES` the frame's count,
/// compiled in): each pixel's samples that no object covered take the background, computed
/// once a pixel, and the mean is encoded into the 8-bit image — instead of the background
/// drawn into every uncovered sample, which llvmpipe shades at twice the cost of a sample
/// (docs/performance.md).
static BACKGROUND_RESOLVE: Shader =
    Shader::fullscreen("environment_background_resolve", "environment.frag")
        .fixed(&["STAGE 0", "MODE 1", "FUSED 1"])
        .varying(&[
            OPERATOR,
            SUN,
            SHARP,
            GAMMA_POWER,
            RESOLVE_SAMPLES,
            UPSAMPLED,
        ]);
/// The resolve's `SAMPLES`: the frame's count (of [`super::shared::MULTISAMPLES`]), or 0
/// where no object is, whose samples all hold alpha 0: the coarse background alone
/// (`UPSAMPLED 1`).
const RESOLVE_SAMPLES: Define = Define {
    name: "SAMPLES",
    values: &[0, 4],
};
/// Whether the resolve reads the background from a coarser draw of it (`UPSAMPLED 1`).
const UPSAMPLED: Define = Define::flag("UPSAMPLED");
/// Stage 1: the prefiltered chain, one level per draw.
static PREFILTER: Shader =
    Shader::fullscreen("environment_prefilter", "environment.frag").fixed(&["STAGE 1"]);
/// Stage 2: the split-sum table.
static LUT: Shader = Shader::fullscreen("environment_lut", "environment.frag").fixed(&["STAGE 2"]);

/// Whether `env`'s background at roughness `level` reads the map itself: below (or near) the
/// first prefiltered level's alpha (`SHARP 1`), else the chain alone.
fn reads_sharp_map(env: &GpuEnvironment, level: f32) -> bool {
    let first_alpha = level_alpha(env.prefiltered.width());
    !(level >= 0.0 && (level * level) as f64 >= 1.01 * first_alpha)
}

/// The environment on the GPU: `maps`, and `env`'s intensity, rotation and options.
fn gpu_environment(gl: &Gl, maps: Precomputed, env: &Environment) -> GpuEnvironment {
    let scale = maps.scale;
    GpuEnvironment {
        gl: gl.clone(),
        map: maps.map,
        prefiltered: maps.prefiltered,
        irradiance: maps.irradiance,
        lut: maps.lut,
        intensity: env.intensity * scale,
        scale,
        sun: maps.sun.map_or(
            GpuSun {
                direction: Vec3::Y,
                irradiance: Vec3::ZERO,
                radius: 0.0,
            },
            |sun| GpuSun {
                // The environment's frame into the world's: the rotation undone backwards.
                direction: into_environment(sun.direction, -env.rotation_deg as f64).as_vec3(),
                irradiance: (sun.irradiance / scale as f64).as_vec3(),
                radius: sun.radius as f32,
            },
        ),
        rotation: env.rotation_deg.to_radians(),
        background_level: match env.background {
            EnvBackground::Map => Some(-1.0),
            EnvBackground::Blur => Some(BLUR_ROUGHNESS),
            EnvBackground::Ambient => None,
        },
        keep_ambient: env.keep_ambient,
        specular_occlusion: env.specular_occlusion,
        energy_compensation: env.energy_compensation,
    }
}

impl EnvironmentPass {
    /// Precomputes `env` and uploads it: the CPU's inputs, then the prefiltered chain and the
    /// split-sum table drawn on the GPU — or all of it read from `cache` when it holds the
    /// same precomputation, which it does after the first.
    pub fn precompute(
        &self,
        programs: &Programs,
        quad: &FullscreenTriangle,
        env: &Environment,
        cache: &Cache,
    ) -> Result<GpuEnvironment> {
        let key = cache
            .dir()
            .map(|_| cache_key(&self.gl, programs, &env.source));
        let cached = match key.and_then(|k| cache.load(CACHE_KIND, k)) {
            Some(payload) => Precomputed::from_payload(&self.gl, &payload)?,
            None => None,
        };
        let maps = match cached {
            Some(maps) => maps,
            None => {
                let maps = self.compute(programs, quad, &env.source_image())?;
                if let Some(k) = key {
                    cache.store(CACHE_KIND, k, &maps.payload());
                }
                maps
            }
        };
        gl::check_error(&self.gl, "precomputing the environment")?;
        Ok(gpu_environment(&self.gl, maps, env))
    }

    /// The precomputation of `source`: the CPU's inputs, the GPU's prefiltered chain and table.
    fn compute(
        &self,
        programs: &Programs,
        quad: &FullscreenTriangle,
        source: &EnvImage,
    ) -> Result<Precomputed> {
        let gl = &self.gl;
        let started = std::time::Instant::now();
        let inputs = Environment::inputs_of(source);
        log::debug!(
            "environment: CPU inputs (sun, mip chain, irradiance) in {:.1} ms",
            started.elapsed().as_secs_f64() * 1e3
        );
        let map = upload_levels(gl, &inputs.chain, inputs.scale)?;
        let irradiance = upload_levels(gl, std::slice::from_ref(&inputs.irradiance), inputs.scale)?;
        let widths = level_widths(inputs.chain[0].width);
        let none: Vec<Option<&[f32]>> = vec![None; widths.len()];
        let prefiltered = Texture::new_float_levels(
            gl,
            glow::RGBA16F,
            glow::RGBA,
            widths[0],
            widths[0] / 2,
            &none,
        )?;
        DrawState::default().apply(gl);
        let program = programs.get(PREFILTER.plain())?;
        let p = &*program;
        p.bind();
        p.texture("u_source", &map);
        let level0 = &inputs.chain[0];
        p.set_vec2(
            "u_source_size",
            Vec2::new(level0.width as f32, level0.height as f32),
        );
        let samples = UniformBuffer::new(gl, MAX_PREFILTER_SAMPLES as usize * 16)?;
        p.block("PrefilterSamples", &samples);
        for (level, &w) in widths.iter().enumerate() {
            let table = prefilter_table(w);
            samples.write(bytemuck::cast_slice(&table));
            p.set_i32("u_count", table.len() as i32);
            let fb = Framebuffer::color_level(gl, &prefiltered, level as u32)?;
            fb.bind();
            p.set_f32("u_alpha", level_alpha(w) as f32);
            p.set_vec2("u_size", Vec2::new(w as f32, (w / 2) as f32));
            quad.draw();
        }
        let lut = Texture::new(gl, lut_desc(), None)?;
        let fb = Framebuffer::new(gl, &[&lut], None)?;
        fb.bind();
        let program = programs.get(LUT.plain())?;
        let p = &*program;
        p.bind();
        p.set_i32("u_samples", LUT_SAMPLES as i32);
        p.set_vec2("u_size", Vec2::splat(LUT_SIDE as f32));
        quad.draw();
        if log::log_enabled!(log::Level::Debug) {
            // Waiting for the GPU only to say how long it took.
            gl::finish(gl);
            log::debug!(
                "environment: uploaded, prefiltered ({} levels) and tabulated by {:.1} ms",
                widths.len(),
                started.elapsed().as_secs_f64() * 1e3
            );
        }
        Ok(Precomputed {
            map,
            map_levels: inputs.chain.len() as u32,
            irradiance,
            prefiltered,
            lut,
            scale: inputs.scale,
            sun: inputs.sun,
        })
    }

    /// The fused and forward frames' background: `env`'s map (or its prefiltered level)
    /// tone-mapped and gamma-encoded into `target` where no object was drawn (stencil 0),
    /// after the objects; what the separate passes' background and tone map give. Nothing is
    /// drawn when the environment leaves the background to the ambient colour.
    pub fn draw_fused_background(
        &self,
        post: &Post,
        target: &Target,
        env: &GpuEnvironment,
        view_projection: &glam::Mat4,
    ) -> Result<()> {
        target.framebuffer.bind();
        DrawState {
            stencil: StencilTest::Equal(0),
            srgb_write: target.srgb(),
            ..Default::default()
        }
        .apply(&self.gl);
        let view = (target, view_projection);
        self.draw_background(post, (&BACKGROUND, 0, 0), env, view, |_| ())
            .map(|_| ())
    }

    /// The multisampled fused frame's resolve and background in one draw into `into` (the
    /// tone-map pass's 8-bit target, bound): each pixel's samples of `frame` that no object
    /// covered (alpha 0: `frame` was cleared to it) show `env`'s background, the same value
    /// [`EnvironmentPass::draw_fused_background`] would have drawn into them, and their mean is
    /// encoded, as the tone-map pass's resolve encodes. A blurred background is drawn first
    /// at a lower resolution where its blur allows ([`background_upsampling`]) and read from
    /// there bilinearly — alone outside `objects` (the rectangle holding the objects, `None`
    /// for any pixel), whose samples all hold alpha 0. Nothing is drawn when `frame` is not
    /// multisampled or the environment leaves the background to the ambient colour.
    pub fn resolve_fused_background(
        &self,
        post: &Post,
        (frame, into): (&Target, &Target),
        env: &GpuEnvironment,
        view_projection: &glam::Mat4,
        objects: Option<[i32; 4]>,
    ) -> Result<()> {
        let (Holds::Multisamples(n), Some(level)) = (frame.holds(), env.background_level) else {
            return Ok(());
        };
        // A blurred background drawn coarser first where its blur spans pixels enough.
        let (w, h) = (into.framebuffer.width(), into.framebuffer.height());
        let k = match reads_sharp_map(env, level) {
            false => background_upsampling(level, &view_rays(view_projection), (w, h)),
            true => 1,
        };
        let mut coarse = self.coarse.borrow_mut();
        log::trace!("the background: {k} x {k} pixels a texel");
        if k > 1 {
            let size = (w.div_ceil(k), h.div_ceil(k));
            let t = Target::fit_holding(&mut coarse, &self.gl, size, false, Holds::Samples(1))?;
            let coarse_view = (t, view_projection);
            self.draw_background(post, (&BACKGROUND, 0, 0), env, coarse_view, |_| ())?;
            into.bind_whole(&self.gl);
        }
        let upsampled = coarse.as_ref().filter(|_| k > 1);
        let whole = [0, 0, w as i32, h as i32];
        let rect = objects.unwrap_or(whole);
        if let (Some(t), true) = (upsampled, rect != whole) {
            // Where no object is, the coarse background alone; the resolve in their rectangle.
            let view = (into, view_projection);
            let coarse_alone = |p: &Program| p.texture("u_background", &t.color);
            self.draw_background(post, (&BACKGROUND_RESOLVE, 0, 1), env, view, coarse_alone)?;
            if rect[2] <= 0 || rect[3] <= 0 {
                return Ok(());
            }
            DrawState {
                srgb_write: into.srgb(),
                scissor: Some(rect),
                ..Default::default()
            }
            .apply(&self.gl);
        }
        let inputs = |p: &Program| {
            p.texture("u_frame", &frame.color);
            if let Some(t) = upsampled {
                p.texture("u_background", &t.color);
            }
        };
        let shader = (&BACKGROUND_RESOLVE, n as i32, i32::from(k > 1));
        self.draw_background(post, shader, env, (into, view_projection), inputs)
            .map(|_| ())
    }

    /// `env`'s background drawn with `shader`'s variant for it (and for its `SAMPLES` and
    /// `UPSAMPLED`) over the whole of `target` (bound, with its draw state), seen through
    /// `view_projection`, after `inputs` bound the shader's own inputs. `false`, and nothing
    /// drawn, when the environment has no background of its own.
    fn draw_background(
        &self,
        post: &Post,
        (shader, samples, upsampled): (&'static Shader, i32, i32),
        env: &GpuEnvironment,
        (target, view_projection): (&Target, &glam::Mat4),
        inputs: impl FnOnce(&Program),
    ) -> Result<bool> {
        let Some(level) = env.background_level else {
            return Ok(false);
        };
        let s = post.settings;
        let sun = i32::from(env.sun.irradiance != Vec3::ZERO);
        let sharp = i32::from(reads_sharp_map(env, level));
        let power = gamma_power(target.inv_gamma(s.gamma));
        let values = [operator(s.tonemap), sun, sharp, power, samples, upsampled];
        let key = shader.variant(&values);
        let program = post.programs.get(key)?;
        let p = &*program;
        p.bind();
        super::shared::bind_environment(p, env, Vec3::ZERO);
        p.set_f32("u_background_level", level);
        p.set_vec3_array("u_view_rays", &view_rays(view_projection));
        let fb = &target.framebuffer;
        p.set_vec2(
            "u_viewport",
            Vec2::new(fb.width() as f32, fb.height() as f32),
        );
        p.set_f32("u_exposure", s.exposure);
        p.set_f32("u_white", s.white_point);
        p.set_f32("u_inv_gamma", target.inv_gamma(s.gamma));
        inputs(p);
        post.quad.draw();
        Ok(true)
    }

    /// Adds `part` of `env`'s light into `target`: with [`EnvPart::Light`], on every object's
    /// pixels, darkened by `ssao` (its result and radius) when it ran, then the background
    /// where no object is.
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        target: &Framebuffer,
        ssao: Option<(&Texture, f32)>,
        env: &GpuEnvironment,
        eye: Vec3,
        part: EnvPart,
    ) -> Result<()> {
        // The mode (light, background, irradiance) and whether there is a sun are compiled
        // in: llvmpipe runs both sides of a uniform branch, which cost every lit pixel the
        // background's and the sun's code (docs/performance.md).
        let sun = i32::from(env.sun.irradiance != Vec3::ZERO);
        let program = |mode: i32, material: i32| -> Result<Rc<Program>> {
            let key = LIGHT.variant(&[i32::from(ssao.is_some()), mode, sun, material]);
            let p = programs.get(key)?;
            target.bind();
            p.bind();
            objects.gbuffer.bind(&p);
            super::shared::bind_environment(&p, env, eye);
            super::shared::bind_ao(&p, ssao, &objects.view);
            Ok(p)
        };
        let background = |stencil: StencilTest, level: f32| -> Result<()> {
            // The map replaces what the ambient pass cleared the background to.
            let p = program(1, 1)?;
            DrawState {
                stencil,
                ..Default::default()
            }
            .apply(&self.gl);
            p.set_f32("u_background_level", level);
            p.set_vec3_array(
                "u_view_rays",
                &super::shared::view_rays(&objects.view_projection),
            );
            p.set_vec2(
                "u_viewport",
                Vec2::new(target.width() as f32, target.height() as f32),
            );
            objects.quad.draw();
            Ok(())
        };
        match part {
            EnvPart::Map => background(StencilTest::Off, -1.0)?,
            EnvPart::Irradiance => objects.draw(&self.gl, &*program(2, 1)?, Blend::Additive),
            EnvPart::Light => {
                objects.by_material(|material, keep| {
                    let p = program(0, material)?;
                    objects.draw_srgb_where(&self.gl, &p, Blend::Additive, false, keep);
                    Ok(())
                })?;
                if let Some(level) = env.background_level {
                    background(StencilTest::Equal(0), level)?;
                }
            }
        }
        Ok(())
    }
}
