//! FXAA, beyond the paper: FXAA 3.11's edge search and blend on the tone-mapped 8-bit image,
//! into a second 8-bit target of the same format (`[render] aa = "fxaa"`).

use super::{Pass, PassInfo, Programs, Shader};
use crate::error::Result;
use crate::gl::{Framebuffer, FullscreenTriangle, Gl, Texture};

use super::shared::Target;

/// FXAA 3.11.
static FXAA: Shader = Shader::fullscreen("fxaa", "fxaa.frag");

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
        programs: &[&FXAA],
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
        let target = Target::fit(
            &mut self.target,
            &self.gl,
            (image.width(), image.height()),
            srgb,
        )?;
        let p = programs.get(FXAA.plain())?;
        p.bind();
        p.texture("u_image", image);
        quad.draw();
        Ok(&target.framebuffer)
    }
}
