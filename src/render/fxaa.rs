//! FXAA, beyond the paper: FXAA 3.11's edge search and blend on the tone-mapped 8-bit image,
//! into a second 8-bit target of the same format (`[render] aa = "fxaa"`).

use super::{Pass, PassInfo, Shader};
use crate::error::Result;
use crate::gl::Gl;
use crate::scene::Antialiasing;

use super::shared::{Post, Target};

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
    /// With `aa = "fxaa"`, antialiases `image` (the tone-map pass's, bilinear) into this
    /// pass's target of the same size and encoding (sRGB images are read decoded and written
    /// encoded) and returns it; else returns `image`.
    pub fn draw<'a>(&'a mut self, post: &Post, image: &'a Target) -> Result<&'a Target> {
        if post.settings.aa != Antialiasing::Fxaa {
            return Ok(image);
        }
        let color = &image.color;
        let size = (color.width(), color.height());
        let target = Target::fit(&mut self.target, &self.gl, size, image.srgb())?;
        let p = post.programs.get(FXAA.plain())?;
        p.bind();
        p.texture("u_image", color);
        post.quad.draw();
        Ok(target)
    }
}
