//! Pass 3: tone mapping and gamma, from the luminance buffer to an 8-bit target.
//! With a power-law gamma the shader encodes and the target is RGBA8; with `Gamma::Srgb` the
//! target is SRGB8_ALPHA8 and `GL_FRAMEBUFFER_SRGB` applies the exact sRGB curve on write.

use super::shared::{inv_gamma, operator, Holds, Post, Target, OPERATOR};
use super::{Pass, PassInfo, ProgramKey, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Framebuffer, Gl, Texture};
use crate::scene::{Gamma, ToneMapper};

/// One program per tone mapper (`OPERATOR`, tonemap.frag's numbering): with the choice a
/// uniform, llvmpipe ran every operator at every pixel, about twice the pass's time
/// (docs/performance.md). A frame compiles only its own.
static TONEMAP: Shader = Shader::fullscreen("tonemap", "tonemap.frag").varying(&[OPERATOR]);

/// The fused frame's background (`BACKGROUND 1`): one luminance, tone-mapped, everywhere.
static BACKGROUND: Shader = Shader::fullscreen("fused_background", "tonemap.frag")
    .fixed(&["BACKGROUND 1"])
    .varying(&[OPERATOR]);

/// The supersampled fused frame's resolve (`RESOLVE 1`): its samples' display values averaged,
/// then gamma.
static RESOLVE: Shader = Shader::fullscreen("fused_resolve", "tonemap.frag").fixed(&["RESOLVE 1"]);
/// The multisampled fused frame's resolve (`RESOLVE 2`): each pixel's samples (`sampler2DMS`)
/// averaged, then gamma.
static RESOLVE_MS: Shader =
    Shader::fullscreen("fused_resolve_multisampled", "tonemap.frag").fixed(&["RESOLVE 2"]);

/// The program that applies `tone_mapper`.
fn program(tone_mapper: ToneMapper) -> ProgramKey {
    TONEMAP.variant(&[operator(tone_mapper)])
}

/// The final pass: its 8-bit target.
pub struct TonemapPass {
    gl: Gl,
    target: Option<Target>,
}

impl Pass for TonemapPass {
    const INFO: PassInfo = PassInfo {
        name: "tonemap",
        about: "luminance → 8-bit: 1 − exp(−L · exposure) (or another tone mapper), then gamma",
        timed: true,
        programs: &[&TONEMAP, &BACKGROUND, &RESOLVE, &RESOLVE_MS],
        views: &[ViewDesc {
            name: "final",
            about: "the final image",
            show: Show::Final,
        }],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(TonemapPass {
            gl: gl.clone(),
            target: None,
        })
    }
}

impl TonemapPass {
    /// The 8-bit image of the last draw, if any.
    pub fn color(&self) -> Option<&Texture> {
        self.target.as_ref().map(|t| &t.color)
    }

    /// The target of the last draw, if any.
    pub fn framebuffer(&self) -> Option<&Framebuffer> {
        self.target.as_ref().map(|t| &t.framebuffer)
    }

    /// Tone-maps `luminance` into the 8-bit target and returns it.
    pub fn draw(&mut self, post: &Post, luminance: &Texture) -> Result<&Target> {
        let k = post.settings.aa.factor();
        self.draw_with(post, luminance, program(post.settings.tonemap), k)
    }

    /// Resolves a supersampled fused frame's samples (tone-mapped already, `supersampled`)
    /// into the 8-bit target: each pixel the mean of its k x k, then gamma — what
    /// [`TonemapPass::draw`] gives from the luminance of the same samples.
    pub fn resolve(&mut self, post: &Post, supersampled: &Target) -> Result<&Target> {
        let source = &supersampled.color;
        match supersampled.holds() {
            Holds::Multisamples(n) => self.draw_with(post, source, RESOLVE_MS.plain(), n),
            Holds::Samples(k) => self.draw_with(post, source, RESOLVE.plain(), k),
            Holds::Image => self.draw_with(post, source, RESOLVE.plain(), 1),
        }
    }

    /// `source` (k x k samples a pixel) into the 8-bit target through `key`.
    fn draw_with(
        &mut self,
        post: &Post,
        source: &Texture,
        key: ProgramKey,
        k: u32,
    ) -> Result<&Target> {
        let (programs, settings, quad) = (post.programs, post.settings, post.quad);
        let gamma = settings.gamma;
        let target = Target::fit(
            &mut self.target,
            &self.gl,
            (settings.width, settings.height),
            gamma == Gamma::Srgb,
        )?;
        let luminance = source;
        let p = programs.get(key)?;
        p.bind();
        p.texture("u_luminance", luminance);
        p.set_f32("u_exposure", settings.exposure);
        p.set_f32("u_white", settings.white_point);
        p.set_i32("u_samples", k as i32);
        p.set_f32("u_inv_gamma", inv_gamma(gamma));
        quad.draw();
        Ok(target)
    }

    /// The fused frame's background: `background` (the luminance the separate passes clear
    /// the buffer to) tone-mapped over all of `target`, the objects' pixels drawn over it next.
    pub fn draw_background(
        &self,
        post: &Post,
        target: &Target,
        background: glam::Vec3,
    ) -> Result<()> {
        let settings = post.settings;
        target.framebuffer.bind();
        crate::gl::DrawState {
            srgb_write: target.srgb(),
            ..Default::default()
        }
        .apply(&self.gl);
        let p = post
            .programs
            .get(BACKGROUND.variant(&[operator(settings.tonemap)]))?;
        p.bind();
        p.set_vec3("u_background", background);
        p.set_f32("u_exposure", settings.exposure);
        p.set_f32("u_white", settings.white_point);
        p.set_i32("u_samples", 1);
        p.set_f32("u_inv_gamma", target.inv_gamma(settings.gamma));
        post.quad.draw();
        Ok(())
    }
}
