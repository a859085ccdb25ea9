//! A multisampled render target: colour and depth-stencil renderbuffers of several samples a
//! pixel behind one framebuffer (the rasteriser covers each sample, the fragment shader runs
//! once a pixel), resolved into a single-sampled framebuffer: each pixel the mean of its
//! samples.

use super::{Framebuffer, Gl};
use crate::error::{Error, Result};
use glow::HasContext;

/// Colour (`color_format`) and DEPTH24_STENCIL8 renderbuffers of `samples` samples a pixel,
/// and the framebuffer that draws into them.
pub struct Multisampled {
    gl: Gl,
    framebuffer: Framebuffer,
    color: glow::Renderbuffer,
    depth_stencil: glow::Renderbuffer,
}

impl Multisampled {
    /// Makes the target, `width` x `height` pixels of `samples` samples each. Fails, naming the
    /// device's limit, where it takes fewer samples.
    pub fn new(gl: &Gl, color_format: u32, samples: u32, width: u32, height: u32) -> Result<Self> {
        // SAFETY: a query, object creation and storage of the sizes given, attachment of the
        // renderbuffers made here (deleted in Drop, after the framebuffer that uses them).
        unsafe {
            let max = gl.get_parameter_i32(glow::MAX_SAMPLES).max(0) as u32;
            if samples > max {
                return Err(Error::Gl(format!(
                    "{samples} samples a pixel: the device takes at most {max}; use aa = \"ssaa2\""
                )));
            }
            let storage = |format: u32| -> Result<glow::Renderbuffer> {
                let rb = gl.create_renderbuffer().map_err(Error::Gl)?;
                gl.bind_renderbuffer(glow::RENDERBUFFER, Some(rb));
                gl.renderbuffer_storage_multisample(
                    glow::RENDERBUFFER,
                    samples as i32,
                    format,
                    width as i32,
                    height as i32,
                );
                Ok(rb)
            };
            let color = storage(color_format)?;
            let depth_stencil = storage(glow::DEPTH24_STENCIL8)?;
            gl.bind_renderbuffer(glow::RENDERBUFFER, None);
            let raw = gl.create_framebuffer().map_err(Error::Gl)?;
            let target = Multisampled {
                gl: gl.clone(),
                framebuffer: Framebuffer {
                    gl: gl.clone(),
                    raw,
                    width,
                    height,
                },
                color,
                depth_stencil,
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(raw));
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::RENDERBUFFER,
                Some(color),
            );
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::DEPTH_STENCIL_ATTACHMENT,
                glow::RENDERBUFFER,
                Some(depth_stencil),
            );
            gl.draw_buffers(&[glow::COLOR_ATTACHMENT0]);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(Error::Gl(format!(
                    "multisampled framebuffer incomplete (status 0x{status:04x}); use aa = \"ssaa2\""
                )));
            }
            Ok(target)
        }
    }

    /// The framebuffer the draws bind.
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }

    /// Resolves the samples into colour attachment 0 of `dst` (the same size): each pixel the
    /// mean of its samples — of their linear values where both are sRGB-encoded and `srgb`.
    pub fn resolve_into(&self, dst: &Framebuffer, srgb: bool) {
        let (w, h) = (
            self.framebuffer.width as i32,
            self.framebuffer.height as i32,
        );
        // SAFETY: a blit between two framebuffers we own, of the same size.
        unsafe {
            let gl = &self.gl;
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.framebuffer.raw));
            gl.read_buffer(glow::COLOR_ATTACHMENT0);
            gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, Some(dst.raw));
            gl.disable(glow::SCISSOR_TEST);
            if srgb {
                gl.enable(glow::FRAMEBUFFER_SRGB);
            }
            let nearest = glow::NEAREST;
            gl.blit_framebuffer(0, 0, w, h, 0, 0, w, h, glow::COLOR_BUFFER_BIT, nearest);
            gl.disable(glow::FRAMEBUFFER_SRGB);
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None);
            gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, None);
        }
    }
}

impl Drop for Multisampled {
    fn drop(&mut self) {
        // SAFETY: deleting the renderbuffers we own, once (the framebuffer deletes itself).
        unsafe {
            self.gl.delete_renderbuffer(self.color);
            self.gl.delete_renderbuffer(self.depth_stencil);
        }
    }
}
