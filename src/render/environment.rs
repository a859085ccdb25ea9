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

use super::gpu_scene::{GpuEnvironment, GpuSun};
use super::shared::{operator, EnvPart, ObjectDraws, Post, Target, OPERATOR};
use super::{Define, Pass, PassInfo, Programs, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{
    self, Blend, DrawState, Framebuffer, FullscreenTriangle, Gl, StencilTest, Texture, TextureDesc,
};
use crate::scene::environment::{
    into_environment, level_alpha, level_widths, EnvBackground, EnvImage, Environment, BLUR_ROUGHNESS, LUT_SAMPLES,
    LUT_SIDE, PREFILTER_LOD_BIAS, prefilter_samples,
};
use crate::gl::Program;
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
}

impl Pass for EnvironmentPass {
    const INFO: PassInfo = PassInfo {
        name: "environment",
        about: "light from an environment map: convolved irradiance and split-sum specular, added",
        timed: true,
        programs: &[&LIGHT, &BACKGROUND, &PREFILTER, &LUT],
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
        Ok(EnvironmentPass { gl: gl.clone() })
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
        Define::flag("SUN"),
        super::shared::MATERIAL,
    ]);
/// The fused and forward frames' background: stage 0's `MODE 1`, tone-mapped (`OPERATOR`) and
/// gamma-encoded (`FUSED 1`), with or without a sun's disc, with or without the sharp map's
/// read (`SHARP 0`: a blurred background past the first prefiltered level's roughness, where
/// the mix with the map is the chain alone).
static BACKGROUND: Shader = Shader::fullscreen("environment_background", "environment.frag")
    .fixed(&["STAGE 0", "MODE 1", "FUSED 1"])
    .varying(&[
        OPERATOR,
        Define::flag("SUN"),
        Define::flag("SHARP"),
    ]);
/// Stage 1: the prefiltered chain, one level per draw.
static PREFILTER: Shader =
    Shader::fullscreen("environment_prefilter", "environment.frag").fixed(&["STAGE 1"]);
/// Stage 2: the split-sum table.
static LUT: Shader = Shader::fullscreen("environment_lut", "environment.frag").fixed(&["STAGE 2"]);

impl EnvironmentPass {
    /// Precomputes `env` and uploads it: the CPU's inputs, then the prefiltered chain and the
    /// split-sum table drawn on the GPU.
    pub fn precompute(
        &self,
        programs: &Programs,
        quad: &FullscreenTriangle,
        env: &Environment,
    ) -> Result<GpuEnvironment> {
        let gl = &self.gl;
        let started = std::time::Instant::now();
        let inputs = env.inputs();
        log::debug!(
            "environment: CPU inputs (sun, mip chain, irradiance) in {:.1} ms",
            started.elapsed().as_secs_f64() * 1e3
        );
        let map = upload_levels(gl, &inputs.chain, inputs.scale)?;
        let irradiance = upload_levels(gl, std::slice::from_ref(&inputs.irradiance), inputs.scale)?;
        let widths = level_widths(inputs.chain[0].width);
        let none: Vec<Option<&[f32]>> = vec![None; widths.len()];
        let prefiltered =
            Texture::new_float_levels(gl, glow::RGBA16F, glow::RGBA, widths[0], widths[0] / 2, &none)?;
        DrawState::default().apply(gl);
        let program = programs.get(PREFILTER.plain())?;
        let p = &*program;
        p.bind();
        p.texture("u_source", &map);
        let source = &inputs.chain[0];
        p.set_vec2("u_source_size", Vec2::new(source.width as f32, source.height as f32));
        p.set_f32("u_lod_bias", PREFILTER_LOD_BIAS as f32);
        for (level, &w) in widths.iter().enumerate() {
            p.set_i32("u_samples", prefilter_samples(w) as i32);
            let fb = Framebuffer::color_level(gl, &prefiltered, level as u32)?;
            fb.bind();
            p.set_f32("u_alpha", level_alpha(w) as f32);
            p.set_vec2("u_size", Vec2::new(w as f32, (w / 2) as f32));
            quad.draw();
        }
        let mut lut_desc = TextureDesc::target(
            glow::RG32F,
            glow::RG,
            glow::FLOAT,
            LUT_SIDE as u32,
            LUT_SIDE as u32,
        );
        lut_desc.filter = glow::LINEAR;
        let lut = Texture::new(gl, lut_desc, None)?;
        let fb = Framebuffer::new(gl, &[&lut], None)?;
        fb.bind();
        let program = programs.get(LUT.plain())?;
        let p = &*program;
        p.bind();
        p.set_i32("u_samples", LUT_SAMPLES as i32);
        p.set_vec2("u_size", Vec2::splat(LUT_SIDE as f32));
        quad.draw();
        gl::check_error(gl, "precomputing the environment")?;
        if log::log_enabled!(log::Level::Debug) {
            // Waiting for the GPU only to say how long it took.
            gl::finish(gl);
            log::debug!(
                "environment: uploaded, prefiltered ({} levels) and tabulated by {:.1} ms",
                widths.len(),
                started.elapsed().as_secs_f64() * 1e3
            );
        }
        Ok(GpuEnvironment {
            gl: gl.clone(),
            map,
            prefiltered,
            irradiance,
            lut,
            intensity: env.intensity * inputs.scale,
            scale: inputs.scale,
            sun: inputs.sun.map_or(
                GpuSun {
                    direction: Vec3::Y,
                    irradiance: Vec3::ZERO,
                    radius: 0.0,
                },
                |sun| GpuSun {
                    // The environment's frame into the world's: the rotation undone backwards.
                    direction: into_environment(sun.direction, -env.rotation_deg as f64).as_vec3(),
                    irradiance: (sun.irradiance / inputs.scale as f64).as_vec3(),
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
        let Some(level) = env.background_level else {
            return Ok(());
        };
        let s = post.settings;
        let sun = i32::from(env.sun.irradiance != Vec3::ZERO);
        // The map is read where the roughness is below (or near) the first level's alpha.
        let first_alpha = level_alpha(env.prefiltered.width());
        let sharp = i32::from(!(level >= 0.0 && (level * level) as f64 >= 1.01 * first_alpha));
        let key = BACKGROUND.variant(&[operator(s.tonemap), sun, sharp]);
        let program = post.programs.get(key)?;
        let p = &*program;
        target.framebuffer.bind();
        DrawState {
            stencil: StencilTest::Equal(0),
            srgb_write: target.srgb(),
            ..Default::default()
        }
        .apply(&self.gl);
        p.bind();
        super::shared::bind_environment(p, env, Vec3::ZERO);
        p.set_f32("u_background_level", level);
        p.set_mat4("u_inverse_view_projection", &view_projection.inverse());
        let fb = &target.framebuffer;
        p.set_vec2("u_viewport", Vec2::new(fb.width() as f32, fb.height() as f32));
        p.set_f32("u_exposure", s.exposure);
        p.set_f32("u_white", s.white_point);
        p.set_f32("u_inv_gamma", target.inv_gamma(s.gamma));
        post.quad.draw();
        Ok(())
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
            p.set_mat4("u_inverse_view_projection", &objects.view_projection.inverse());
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
