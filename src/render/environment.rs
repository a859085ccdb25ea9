//! Light from an environment (beyond the paper): one more additive pass into the luminance
//! buffer, after the ambient term and before the lights — the environment's diffuse
//! (spherical-harmonic irradiance) and specular (split sum over the prefiltered map) on every
//! object's pixels, then the map as the background where no object is.
//!
//! Precomputed once per environment when the scene is uploaded ([`EnvironmentPass::precompute`]):
//! on the CPU the small inputs (the background map, a 256-wide copy, 9 SH coefficients of the
//! irradiance), on the GPU the six prefiltered levels and the split-sum table (stages 1 and 2
//! of environment.frag; `scene::environment` is their CPU mirror, which the tests compare).

use super::gpu_scene::ObjectDraws;
use super::{Pass, PassInfo, ProgramDesc, Programs, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{
    self, Blend, DrawState, Framebuffer, FullscreenTriangle, Gl, StencilTest, Texture, TextureDesc,
};
use crate::scene::environment::{
    EnvBackground, EnvImage, Environment, BLUR_ROUGHNESS, LEVELS, LUT_SAMPLES, LUT_SIDE,
    prefilter_samples, PREFILTER_WIDTH,
};
use glam::{Vec2, Vec3};

/// An environment on the GPU.
pub struct GpuEnvironment {
    gl: Gl,
    prefiltered: Texture,
    lut: Texture,
    background: Texture,
    sh: [Vec3; 9],
    intensity: f32,
    rotation: f32,
    /// What the background shows where no object is: the map (`Some(-1)`), a prefiltered
    /// level of it (`Some(roughness)`), or the ambient colour (`None`).
    background_level: Option<f32>,
    /// Keep the flat ambient term too.
    pub keep_ambient: bool,
    specular_occlusion: bool,
    energy_compensation: bool,
}

/// An equirectangular map as an RGB16F texture, bilinear, repeating across, clamped down.
fn upload_map(gl: &Gl, img: &EnvImage) -> Result<Texture> {
    let mut desc = TextureDesc::target(glow::RGB16F, glow::RGB, glow::FLOAT, img.width, img.height);
    desc.filter = glow::LINEAR;
    let data: Vec<f32> = img.texels.iter().flatten().copied().collect();
    let t = Texture::new(gl, desc, Some(bytemuck::cast_slice(&data)))?;
    t.set_sampling(glow::LINEAR, glow::LINEAR, glow::REPEAT, glow::CLAMP_TO_EDGE);
    Ok(t)
}

impl GpuEnvironment {
    /// Prefiltered level `level` read back: RGBA per texel, rows top-down (v = 0 first), as
    /// [`EnvImage`] holds them.
    pub fn read_prefiltered(&self, level: u32) -> Result<Vec<[f32; 4]>> {
        let fb = Framebuffer::color_layer(&self.gl, &self.prefiltered, level)?;
        let mut out = vec![[0f32; 4]; (fb.width() * fb.height()) as usize];
        fb.read(0, glow::RGBA, glow::FLOAT, bytemuck::cast_slice_mut(&mut out));
        Ok(out)
    }

    /// The split-sum table read back, n·v across, roughness down (as `split_sum_table`).
    pub fn read_lut(&self) -> Result<Vec<[f32; 2]>> {
        let fb = Framebuffer::new(&self.gl, &[&self.lut], None)?;
        let mut out = vec![[0f32; 2]; LUT_SIDE * LUT_SIDE];
        fb.read(0, glow::RG, glow::FLOAT, bytemuck::cast_slice_mut(&mut out));
        Ok(out)
    }

    /// The irradiance's SH coefficients.
    pub fn sh(&self) -> [Vec3; 9] {
        self.sh
    }
}

/// The environment pass (it draws into the lighting pass's luminance buffer).
pub struct EnvironmentPass {
    gl: Gl,
}

/// Which part of the environment's light a draw adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvPart {
    /// Its light on the objects, then the background (the frame's).
    Light,
    /// The map itself over the whole target (the `environment` view).
    Map,
    /// The irradiance E(n) / π on the objects (the `irradiance` view).
    Irradiance,
}

impl Pass for EnvironmentPass {
    const INFO: PassInfo = PassInfo {
        name: "environment",
        about: "light from an environment map: SH irradiance and split-sum specular, added",
        timed: true,
        programs: &[
            ProgramDesc::fullscreen_with("environment", "environment.frag", &["STAGE 0"]),
            ProgramDesc::fullscreen_with(
                "environment_ssao",
                "environment.frag",
                &["STAGE 0", "SSAO 1"],
            ),
            ProgramDesc {
                name: "environment_prefilter",
                vertex: "fullscreen.vert",
                fragment: "environment.frag",
                defines: &["STAGE 1"],
            },
            ProgramDesc {
                name: "environment_lut",
                vertex: "fullscreen.vert",
                fragment: "environment.frag",
                defines: &["STAGE 2"],
            },
        ],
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

impl EnvironmentPass {
    /// The program its light and views draw with, as SSAO ran or not.
    pub fn program(ssao: bool) -> &'static str {
        super::ssao::with_ssao(ssao, "environment", "environment_ssao")
    }

    /// Precomputes `env` and uploads it: the CPU's inputs, then the prefiltered levels and the
    /// split-sum table drawn on the GPU.
    pub fn precompute(
        &self,
        programs: &Programs,
        quad: &FullscreenTriangle,
        env: &Environment,
    ) -> Result<GpuEnvironment> {
        let gl = &self.gl;
        let inputs = env.inputs();
        let source = upload_map(gl, &inputs.small)?;
        let background = upload_map(gl, &inputs.background)?;
        let (w, h) = (PREFILTER_WIDTH, PREFILTER_WIDTH / 2);
        let prefiltered = Texture::new_color_array(gl, w, h, LEVELS as u32, None)?;
        DrawState::default().apply(gl);
        let p = programs.get("environment_prefilter");
        p.bind();
        p.texture("u_source", &source);
        p.set_vec2("u_size", Vec2::new(w as f32, h as f32));
        for level in 0..LEVELS {
            let fb = Framebuffer::color_layer(gl, &prefiltered, level as u32)?;
            fb.bind();
            // Level 0 is the mirror: the map itself, sampled at the level's texels.
            let roughness = level as f32 / (LEVELS - 1) as f32;
            p.set_f32("u_roughness", roughness);
            p.set_i32("u_samples", prefilter_samples(level) as i32);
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
        let p = programs.get("environment_lut");
        p.bind();
        p.set_i32("u_samples", LUT_SAMPLES as i32);
        p.set_vec2("u_size", Vec2::splat(LUT_SIDE as f32));
        quad.draw();
        gl::check_error(gl, "precomputing the environment")?;
        Ok(GpuEnvironment {
            gl: gl.clone(),
            prefiltered,
            lut,
            background,
            sh: inputs.irradiance_sh.map(Vec3::from_array),
            intensity: env.intensity,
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
    ) {
        let p = programs.get(Self::program(ssao.is_some()));
        target.bind();
        p.bind();
        objects.gbuffer.bind(p);
        p.texture("u_prefiltered", &env.prefiltered);
        p.texture("u_lut", &env.lut);
        p.texture("u_background", &env.background);
        p.set_vec3_array("u_sh", &env.sh);
        p.set_f32("u_intensity", env.intensity);
        p.set_f32("u_rotation", env.rotation);
        p.set_vec3("u_camera_position", eye);
        p.set_i32("u_specular_occlusion", env.specular_occlusion as i32);
        p.set_i32("u_energy_compensation", env.energy_compensation as i32);
        super::ssao::bind_result(p, ssao, &objects.view);
        let background = |stencil: StencilTest, level: f32| {
            // The map replaces what the ambient pass cleared the background to.
            DrawState {
                stencil,
                ..Default::default()
            }
            .apply(&self.gl);
            p.set_i32("u_mode", 1);
            p.set_f32("u_background_level", level);
            p.set_mat4("u_inverse_view_projection", &objects.view_projection.inverse());
            p.set_vec2(
                "u_viewport",
                Vec2::new(target.width() as f32, target.height() as f32),
            );
            objects.quad.draw();
        };
        match part {
            EnvPart::Map => background(StencilTest::Off, -1.0),
            EnvPart::Irradiance => {
                p.set_i32("u_mode", 2);
                objects.draw(&self.gl, p, Blend::Additive);
            }
            EnvPart::Light => {
                p.set_i32("u_mode", 0);
                objects.draw(&self.gl, p, Blend::Additive);
                if let Some(level) = env.background_level {
                    background(StencilTest::Equal(0), level);
                }
            }
        }
    }
}
