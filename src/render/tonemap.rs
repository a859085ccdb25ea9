//! Pass 3: tone mapping and gamma, from the luminance buffer to an 8-bit target.
//! With a power-law gamma the shader encodes and the target is RGBA8; with `Gamma::Srgb` the
//! target is SRGB8_ALPHA8 and `GL_FRAMEBUFFER_SRGB` applies the exact sRGB curve on write.

use super::Shaders;
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, FullscreenTriangle, Gl, Program, Texture, TextureDesc};
use crate::scene::Gamma;
use glow::HasContext;

struct Target {
    color: Texture,
    framebuffer: Framebuffer,
    srgb: bool,
}

/// The final pass: its program and its 8-bit target.
pub struct TonemapPass {
    gl: Gl,
    program: Program,
    target: Option<Target>,
}

impl TonemapPass {
    /// Compiles the program; the target is made on first use.
    pub fn new(gl: &Gl, shaders: &Shaders) -> Result<Self> {
        Ok(TonemapPass {
            gl: gl.clone(),
            program: Self::compile(gl, shaders)?,
            target: None,
        })
    }

    /// Compiles the pass's program.
    pub fn compile(gl: &Gl, shaders: &Shaders) -> Result<Program> {
        let program = shaders.program(gl, "fullscreen.vert", "tonemap.frag")?;
        program.bind();
        program.set_i32("u_luminance", 0);
        Ok(program)
    }

    /// Replaces the program (shader reloading).
    pub fn set_program(&mut self, program: Program) {
        self.program = program;
    }

    /// The target of the last draw, if any.
    pub fn framebuffer(&self) -> Option<&Framebuffer> {
        self.target.as_ref().map(|t| &t.framebuffer)
    }

    /// Tone-maps `luminance` into the 8-bit target and returns its framebuffer (for read-back).
    pub fn draw(
        &mut self,
        luminance: &Texture,
        exposure: f32,
        gamma: Gamma,
        quad: &FullscreenTriangle,
    ) -> Result<&Framebuffer> {
        let (w, h) = (luminance.width(), luminance.height());
        let srgb = gamma == Gamma::Srgb;
        let stale = match &self.target {
            Some(t) => (t.color.width(), t.color.height(), t.srgb) != (w, h, srgb),
            None => true,
        };
        if stale {
            let format = if srgb {
                glow::SRGB8_ALPHA8
            } else {
                glow::RGBA8
            };
            let color = Texture::new(
                &self.gl,
                TextureDesc::target(format, glow::RGBA, glow::UNSIGNED_BYTE, w, h),
                None,
            )?;
            let framebuffer = Framebuffer::new(&self.gl, &[&color], None)?;
            self.target = Some(Target {
                color,
                framebuffer,
                srgb,
            });
        }
        let target = self.target.as_ref().expect("made above");
        target.framebuffer.bind();
        DrawState::default().apply(&self.gl);
        // SAFETY: toggling sRGB encoding for this draw only.
        unsafe {
            if srgb {
                self.gl.enable(glow::FRAMEBUFFER_SRGB);
            }
        }
        luminance.bind(0);
        self.program.bind();
        self.program.set_f32("u_exposure", exposure);
        self.program.set_f32(
            "u_inv_gamma",
            match gamma {
                Gamma::Power(g) => 1.0 / g,
                Gamma::Srgb => 1.0,
            },
        );
        quad.draw();
        // SAFETY: as above.
        unsafe { self.gl.disable(glow::FRAMEBUFFER_SRGB) }
        Ok(&target.framebuffer)
    }
}
