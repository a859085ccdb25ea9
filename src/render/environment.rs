//! Light from an environment (beyond the paper): one more additive pass into the luminance
//! buffer, after the ambient term and before the lights — the environment's diffuse
//! (spherical-harmonic irradiance) and specular (split sum over the prefiltered map) on every
//! object's pixels, then the map as the background where no object is. The precomputation is
//! `scene::environment` (CPU, once per scene upload); this module uploads and draws it.

use super::gpu_scene::ObjectDraws;
use super::{Pass, PassInfo, ProgramDesc, Programs};
use crate::error::Result;
use crate::gl::{Blend, DrawState, Framebuffer, Gl, StencilTest, Texture, TextureDesc};
use crate::scene::environment::{EnvBackground, EnvImage, Environment, LEVELS, LUT_SIDE};
use glam::{Mat4, Vec3};

/// An environment on the GPU.
pub struct GpuEnvironment {
    prefiltered: Texture,
    lut: Texture,
    background: Texture,
    sh: [Vec3; 9],
    intensity: f32,
    rotation: f32,
    /// Draw the map as the background (else the ambient colour stays).
    pub map_background: bool,
    /// Keep the flat ambient term too.
    pub keep_ambient: bool,
}

fn rgb(img: &EnvImage) -> Vec<f32> {
    img.texels.iter().flatten().copied().collect()
}

impl GpuEnvironment {
    /// Precomputes (CPU) and uploads `env`.
    pub fn new(gl: &Gl, env: &Environment) -> Result<Self> {
        let start = std::time::Instant::now();
        let maps = env.precompute();
        log::debug!(
            "environment precomputed in {:.1} ms",
            start.elapsed().as_secs_f64() * 1e3
        );
        let (w, h) = (maps.prefiltered[0].width, maps.prefiltered[0].height);
        let levels: Vec<f32> = maps.prefiltered.iter().flat_map(rgb).collect();
        let prefiltered = Texture::new_rgb_array(gl, w, h, LEVELS as u32, &levels)?;
        let mut lut_desc = TextureDesc::target(
            glow::RG32F,
            glow::RG,
            glow::FLOAT,
            LUT_SIDE as u32,
            LUT_SIDE as u32,
        );
        lut_desc.filter = glow::LINEAR;
        let lut_data: Vec<f32> = maps.lut.iter().flatten().copied().collect();
        let lut = Texture::new(gl, lut_desc, Some(bytemuck::cast_slice(&lut_data)))?;
        let b = &maps.background;
        let mut bg_desc = TextureDesc::target(glow::RGB16F, glow::RGB, glow::FLOAT, b.width, b.height);
        bg_desc.filter = glow::LINEAR;
        let background = Texture::new(gl, bg_desc, Some(bytemuck::cast_slice(&rgb(b))))?;
        background.set_sampling(glow::LINEAR, glow::LINEAR, glow::REPEAT, glow::CLAMP_TO_EDGE);
        Ok(GpuEnvironment {
            prefiltered,
            lut,
            background,
            sh: maps.irradiance_sh.map(Vec3::from_array),
            intensity: env.intensity,
            rotation: env.rotation_deg.to_radians(),
            map_background: env.background == EnvBackground::Map,
            keep_ambient: env.keep_ambient,
        })
    }
}

/// The environment pass (it draws into the lighting pass's luminance buffer).
pub struct EnvironmentPass {
    gl: Gl,
}

impl Pass for EnvironmentPass {
    const INFO: PassInfo = PassInfo {
        name: "environment",
        about: "light from an environment map: SH irradiance and split-sum specular, added",
        timed: true,
        programs: &[ProgramDesc::fullscreen("environment", "environment.frag")],
        views: &[],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(EnvironmentPass { gl: gl.clone() })
    }
}

impl EnvironmentPass {
    /// Adds `env`'s light on every object's pixels of `target`, then (with a map background)
    /// the map where no object is.
    pub fn draw(
        &self,
        programs: &Programs,
        objects: &ObjectDraws,
        target: &Framebuffer,
        env: &GpuEnvironment,
        eye: Vec3,
        view_projection: &Mat4,
    ) {
        let p = programs.get("environment");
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
        p.set_i32("u_mode", 0);
        objects.draw(&self.gl, p, Blend::Additive);
        if env.map_background {
            DrawState {
                stencil: StencilTest::Equal(0),
                ..Default::default()
            }
            .apply(&self.gl);
            p.set_i32("u_mode", 1);
            p.set_mat4("u_inverse_view_projection", &view_projection.inverse());
            p.set_vec2(
                "u_viewport",
                glam::Vec2::new(target.width() as f32, target.height() as f32),
            );
            objects.quad.draw();
        }
    }
}
