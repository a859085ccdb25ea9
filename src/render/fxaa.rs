//! FXAA, beyond the paper: FXAA 3.11's edge search and blend on the tone-mapped 8-bit image,
//! into a second 8-bit target of the same format (`[render] aa = "fxaa"`).

use super::{Pass, PassInfo, ProgramDesc, Programs};
use crate::error::Result;
use crate::gl::{DrawState, Framebuffer, FullscreenTriangle, Gl, Texture, TextureDesc};

struct Target {
    color: Texture,
    framebuffer: Framebuffer,
    format: u32,
}

/// The FXAA pass: its 8-bit target.
pub struct FxaaPass {
    gl: Gl,
    target: Option<Target>,
}

impl Pass for FxaaPass {
    const INFO: PassInfo = PassInfo {
        name: "fxaa",
        about: "FXAA 3.11 on the tone-mapped image (when aa = \"fxaa\")",
        // Drawn by `Renderer::tonemap`, after the timed frame: its time is in "tonemap".
        timed: false,
        programs: &[ProgramDesc::fullscreen("fxaa", "fxaa.frag")],
        views: &[],
    };

    fn new(gl: &Gl) -> Result<Self> {
        Ok(FxaaPass {
            gl: gl.clone(),
            target: None,
        })
    }
}

impl FxaaPass {
    /// Antialiases `image` (the tone-map pass's, bilinear) into this pass's target of the same
    /// size; `srgb`: the image and the target are sRGB-encoded (read decoded, written encoded).
    pub fn draw(
        &mut self,
        programs: &Programs,
        image: &Texture,
        srgb: bool,
        quad: &FullscreenTriangle,
    ) -> Result<&Framebuffer> {
        let (w, h) = (image.width(), image.height());
        let format = if srgb {
            glow::SRGB8_ALPHA8
        } else {
            glow::RGBA8
        };
        let stale = match &self.target {
            Some(t) => (t.color.width(), t.color.height(), t.format) != (w, h, format),
            None => true,
        };
        if stale {
            let color = Texture::new(
                &self.gl,
                TextureDesc::target(format, glow::RGBA, glow::UNSIGNED_BYTE, w, h),
                None,
            )?;
            let framebuffer = Framebuffer::new(&self.gl, &[&color], None)?;
            self.target = Some(Target {
                color,
                framebuffer,
                format,
            });
        }
        let target = self.target.as_ref().expect("made above");
        target.framebuffer.bind();
        DrawState {
            srgb_write: srgb,
            ..Default::default()
        }
        .apply(&self.gl);
        let p = programs.get("fxaa");
        p.bind();
        p.texture("u_image", image);
        quad.draw();
        Ok(&target.framebuffer)
    }
}
