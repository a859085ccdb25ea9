//! A multisampled render target: a colour texture and a depth-stencil renderbuffer of several
//! samples a pixel behind one framebuffer (the rasteriser covers each sample, the fragment
//! shader runs once a pixel). A shader resolves it (`sampler2DMS`, `texelFetch` of each
//! sample): llvmpipe's `glBlitFramebuffer` resolve compiled a blit program of its own at its
//! first use, tens of milliseconds of a process's start.

use super::{Framebuffer, Gl, Texture, TextureDesc};
use crate::error::{Error, Result};
use glow::HasContext;

/// A renderbuffer, deleted when dropped.
pub struct Renderbuffer {
    gl: Gl,
    raw: glow::Renderbuffer,
}

impl Drop for Renderbuffer {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_renderbuffer(self.raw) }
    }
}

/// A `TEXTURE_2D_MULTISAMPLE` colour texture and a DEPTH24_STENCIL8 renderbuffer of
/// `samples` samples a pixel, and the framebuffer that draws into them.
pub struct Multisampled {
    /// The colour samples, for a `sampler2DMS`.
    pub color: Texture,
    /// The framebuffer the draws bind.
    pub framebuffer: Framebuffer,
    /// Its depth and stencil, a sample each.
    pub depth_stencil: Renderbuffer,
}

impl Multisampled {
    /// Makes the target, `width` x `height` pixels of `samples` samples each, colour in
    /// `color_format`. Fails, naming the device's limit, where it takes fewer samples.
    pub fn new(gl: &Gl, color_format: u32, samples: u32, width: u32, height: u32) -> Result<Self> {
        // SAFETY: queries, object creation and storage of the sizes given, attachment of the
        // texture and renderbuffer made here (owned by the result with the framebuffer).
        unsafe {
            let max = gl.get_parameter_i32(glow::MAX_SAMPLES).max(0) as u32;
            if samples > max {
                return Err(Error::Gl(format!(
                    "{samples} samples a pixel: the device takes at most {max}; use aa = \"ssaa2\""
                )));
            }
            let raw = gl.create_texture().map_err(Error::Gl)?;
            let t = glow::TEXTURE_2D_MULTISAMPLE;
            gl.bind_texture(t, Some(raw));
            let (w, h) = (width as i32, height as i32);
            gl.tex_image_2d_multisample(t, samples as i32, color_format as i32, w, h, true);
            gl.bind_texture(t, None);
            let desc = TextureDesc::target(color_format, glow::RGBA, glow::FLOAT, width, height);
            let color = Texture::wrap(gl, raw, desc, t);
            let rb = glow::RENDERBUFFER;
            let depth_stencil = Renderbuffer {
                gl: gl.clone(),
                raw: gl.create_renderbuffer().map_err(Error::Gl)?,
            };
            gl.bind_renderbuffer(rb, Some(depth_stencil.raw));
            gl.renderbuffer_storage_multisample(rb, samples as i32, glow::DEPTH24_STENCIL8, w, h);
            gl.bind_renderbuffer(rb, None);
            let framebuffer = Framebuffer {
                gl: gl.clone(),
                raw: gl.create_framebuffer().map_err(Error::Gl)?,
                width,
                height,
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(framebuffer.raw));
            let color0 = glow::COLOR_ATTACHMENT0;
            gl.framebuffer_texture_2d(glow::FRAMEBUFFER, color0, t, Some(raw), 0);
            let ds = glow::DEPTH_STENCIL_ATTACHMENT;
            gl.framebuffer_renderbuffer(glow::FRAMEBUFFER, ds, rb, Some(depth_stencil.raw));
            gl.draw_buffers(&[color0]);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(Error::Gl(format!(
                    "multisampled framebuffer incomplete (status 0x{status:04x}); use aa = \"ssaa2\""
                )));
            }
            Ok(Multisampled {
                color,
                framebuffer,
                depth_stencil,
            })
        }
    }
}
