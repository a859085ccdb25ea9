//! Pass 3: tone mapping and gamma, from the luminance buffer to an 8-bit target.
//! With a power-law gamma the shader encodes and the target is RGBA8; with `Gamma::Srgb` the
//! target is SRGB8_ALPHA8 and `GL_FRAMEBUFFER_SRGB` applies the exact sRGB curve on write.

use super::shared::{
    gamma_power, inv_gamma, operator, Holds, Post, Target, GAMMA_POWER, MULTISAMPLES, OPERATOR,
};
use super::{Pass, PassInfo, ProgramKey, Shader, Show, ViewDesc};
use crate::error::Result;
use crate::gl::{Framebuffer, Gl, Texture};
use crate::scene::{Gamma, ToneMapper};

/// One program per tone mapper (`OPERATOR`, tonemap.frag's numbering): with the choice a
/// uniform, llvmpipe ran every operator at every pixel, about twice the pass's time
/// (docs/performance.md). A frame compiles only its own; the power gamma or none
/// (`GAMMA_POWER`) is compiled in too.
static TONEMAP: Shader =
    Shader::fullscreen("tonemap", "tonemap.frag").varying(&[OPERATOR, GAMMA_POWER]);

/// The supersampled fused frame's resolve (`RESOLVE 1`): its samples' display values averaged,
/// then gamma.
static RESOLVE: Shader = Shader::fullscreen("fused_resolve", "tonemap.frag")
    .fixed(&["RESOLVE 1"])
    .varying(&[GAMMA_POWER]);
/// The multisampled fused frame's resolve (`RESOLVE 2`): each pixel's `SAMPLES` samples
/// (`sampler2DMS`) averaged, then gamma.
static RESOLVE_MS: Shader = Shader::fullscreen("fused_resolve_multisampled", "tonemap.frag")
    .fixed(&["RESOLVE 2"])
    .varying(&[MULTISAMPLES, GAMMA_POWER]);

/// The program that applies `tone_mapper`, encoding with `gamma`.
fn program(tone_mapper: ToneMapper, gamma: Gamma) -> ProgramKey {
    TONEMAP.variant(&[operator(tone_mapper), gamma_power(inv_gamma(gamma))])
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
        programs: &[&TONEMAP, &RESOLVE, &RESOLVE_MS],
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
        let key = program(post.settings.tonemap, post.settings.gamma);
        self.draw_with(post, luminance, key, k)
    }

    /// Resolves a supersampled fused frame's samples (tone-mapped already, `supersampled`)
    /// into the 8-bit target: each pixel the mean of its k x k, then gamma — what
    /// [`TonemapPass::draw`] gives from the luminance of the same samples.
    pub fn resolve(&mut self, post: &Post, supersampled: &Target) -> Result<&Target> {
        let source = &supersampled.color;
        let power = gamma_power(inv_gamma(post.settings.gamma));
        match supersampled.holds() {
            Holds::Multisamples(n) => {
                let key = RESOLVE_MS.variant(&[n as i32, power]);
                self.draw_with(post, source, key, n)
            }
            Holds::Samples(k) => self.draw_with(post, source, RESOLVE.variant(&[power]), k),
            Holds::Image => self.draw_with(post, source, RESOLVE.variant(&[power]), 1),
        }
    }

    /// The 8-bit target for `post`'s settings (remade when they changed), bound, for a draw
    /// of the final image into it by another pass (the environment's resolve of a
    /// multisampled fused frame with its background).
    pub fn fit(&mut self, post: &Post) -> Result<&Target> {
        let s = post.settings;
        let size = (s.width, s.height);
        Target::fit(&mut self.target, &self.gl, size, s.gamma == Gamma::Srgb)
    }

    /// The target of the last draw, if any.
    pub fn target(&self) -> Option<&Target> {
        self.target.as_ref()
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
        let target = self.fit(post)?;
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
    /// One colour everywhere, so a clear to [`background_value`] rather than a full-screen
    /// draw (which llvmpipe shades pixel by pixel).
    pub fn draw_background(
        &self,
        post: &Post,
        target: &Target,
        background: glam::Vec3,
    ) -> Result<()> {
        // The value is encoded already: no sRGB conversion of the clear colour.
        crate::gl::DrawState::default().apply(&self.gl);
        let value = background_value(post.settings, background, target.srgb(), target.holds());
        let clear = [crate::gl::Clear::Color(0, value)];
        target.framebuffer.clear(&clear);
        Ok(())
    }
}

/// What the fused frame's target holds where it shows the background: `background` tone-mapped
/// by the CPU mirror of tonemap.glsl (`reference::tonemap::map`, the same operator, exposure
/// and white point), encoded as the target keeps it — the sRGB curve (`srgb`) or the gamma of
/// the 8-bit image, none in samples the resolve encodes — and, in an 8-bit target, rounded to
/// its byte, so the clear stores exactly that byte.
pub fn background_value(
    settings: &crate::scene::RenderSettings,
    background: glam::Vec3,
    srgb: bool,
    holds: Holds,
) -> [f32; 4] {
    use crate::reference::tonemap::{linear_to_srgb, map};
    let exposed = background.as_dvec3() * f64::from(settings.exposure);
    let display = map(settings.tonemap, exposed, f64::from(settings.white_point));
    let inv_gamma = f64::from(holds.inv_gamma(settings.gamma));
    let eight_bit = holds == Holds::Image || srgb;
    let encode = |d: f64| {
        let e = if srgb {
            linear_to_srgb(d)
        } else {
            d.powf(inv_gamma)
        };
        match eight_bit {
            true => (e * 255.0).round() / 255.0,
            false => e,
        }
    };
    let [r, g, b] = display.to_array().map(|d| encode(d) as f32);
    [r, g, b, 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::tonemap::tonemap_byte;
    use crate::scene::RenderSettings;

    /// The clear's value against the final pass's byte worked independently
    /// (`tonemap_byte`: 1 − exp(−L · exposure), then the power law or the sRGB curve).
    #[test]
    fn background_clears_to_the_final_pass_byte() {
        let mut settings = RenderSettings::default();
        let background = glam::Vec3::new(0.0, 3.0, 40.0);
        let want = |gamma| {
            background
                .to_array()
                .map(|l| tonemap_byte(l as f64, 0.1, gamma))
        };
        let got = |s: &RenderSettings, srgb| {
            let v = background_value(s, background, srgb, Holds::Image);
            [v[0], v[1], v[2]].map(|c| {
                let byte = c * 255.0;
                assert!((byte - byte.round()).abs() < 1e-3, "{c} is not a byte");
                byte.round() as u8
            })
        };
        assert_eq!(got(&settings, false), want(Some(2.2)));
        settings.gamma = Gamma::Srgb;
        assert_eq!(got(&settings, true), want(None));
        assert_eq!(
            background_value(&settings, background, true, Holds::Image)[3],
            1.0
        );
    }

    /// Samples the resolve encodes hold display values as they are: no gamma, no rounding.
    #[test]
    fn background_samples_stay_linear() {
        let settings = RenderSettings::default();
        let v = background_value(&settings, glam::Vec3::splat(2.0), false, Holds::Samples(2));
        let want = 1.0 - (-0.2f64).exp();
        for c in &v[..3] {
            assert!((f64::from(*c) - want).abs() < 1e-6, "{c} against {want}");
        }
    }
}
