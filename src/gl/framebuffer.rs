use super::{Gl, Texture};
use crate::error::{Error, Result};
use glow::HasContext;

/// What [`Framebuffer::clear`] clears.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Clear {
    /// Colour attachment `index` to a value.
    Color(u32, [f32; 4]),
    /// Unsigned-integer colour attachment `index` (e.g. R32UI) to a value.
    ColorUint(u32, [u32; 4]),
    /// The depth attachment to a depth.
    Depth(f32),
    /// The depth-stencil attachment to a depth and a stencil value.
    DepthStencil(f32, i32),
}

/// An owned framebuffer object. It does not own its attachments: the pass that made it owns both,
/// and keeps the textures alive as long as the framebuffer.
pub struct Framebuffer {
    pub(super) gl: Gl,
    pub(super) raw: glow::Framebuffer,
    pub(super) width: u32,
    pub(super) height: u32,
}

impl Framebuffer {
    /// Makes a framebuffer with `colors` on `COLOR_ATTACHMENT0..n` (all drawn to) and an optional
    /// depth (or depth-stencil) texture attached at `depth_attachment`, e.g.
    /// `glow::DEPTH_STENCIL_ATTACHMENT`. Fails unless the result is complete.
    pub fn new(gl: &Gl, colors: &[&Texture], depth: Option<(&Texture, u32)>) -> Result<Self> {
        let size = colors
            .first()
            .map(|t| (t.width(), t.height()))
            .or(depth.map(|(t, _)| (t.width(), t.height())))
            .ok_or_else(|| Error::Gl("a framebuffer needs at least one attachment".into()))?;
        // SAFETY: object creation and attachment of textures that outlive this call.
        unsafe {
            let raw = gl.create_framebuffer().map_err(Error::Gl)?;
            let fb = Framebuffer {
                gl: gl.clone(),
                raw,
                width: size.0,
                height: size.1,
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(raw));
            let mut draw_buffers = Vec::with_capacity(colors.len());
            for (i, tex) in colors.iter().enumerate() {
                let attachment = glow::COLOR_ATTACHMENT0 + i as u32;
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    attachment,
                    glow::TEXTURE_2D,
                    Some(tex.raw()),
                    0,
                );
                draw_buffers.push(attachment);
            }
            if let Some((tex, attachment)) = depth {
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    attachment,
                    glow::TEXTURE_2D,
                    Some(tex.raw()),
                    0,
                );
            }
            if draw_buffers.is_empty() {
                gl.draw_buffer(glow::NONE);
                gl.read_buffer(glow::NONE);
            } else {
                gl.draw_buffers(&draw_buffers);
            }
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(Error::Gl(format!(
                    "framebuffer incomplete (status 0x{status:04x}); the device may not support these render target formats"
                )));
            }
            Ok(fb)
        }
    }

    /// A depth-only framebuffer on one face (0..6: +X, −X, +Y, −Y, +Z, −Z) of a cube depth map.
    pub fn cube_face(gl: &Gl, cube: &Texture, face: u32) -> Result<Self> {
        Self::depth_only(gl, cube, |gl, raw| {
            // SAFETY: attaching a texture that outlives the framebuffer's use.
            unsafe {
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    glow::DEPTH_ATTACHMENT,
                    glow::TEXTURE_CUBE_MAP_POSITIVE_X + face,
                    Some(raw),
                    0,
                )
            }
        })
    }

    /// A depth-only framebuffer on one layer of a depth array texture.
    pub fn array_layer(gl: &Gl, array: &Texture, layer: u32) -> Result<Self> {
        Self::depth_only(gl, array, |gl, raw| {
            // SAFETY: as cube_face.
            unsafe {
                gl.framebuffer_texture_layer(
                    glow::FRAMEBUFFER,
                    glow::DEPTH_ATTACHMENT,
                    Some(raw),
                    0,
                    layer as i32,
                )
            }
        })
    }

    /// A framebuffer drawing into mip level `level` of a 2D colour texture (no depth), its
    /// viewport that level's size.
    pub fn color_level(gl: &Gl, texture: &Texture, level: u32) -> Result<Self> {
        let mut fb = Self::single(gl, texture, true, |gl, raw| {
            // SAFETY: as cube_face.
            unsafe {
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    glow::COLOR_ATTACHMENT0,
                    glow::TEXTURE_2D,
                    Some(raw),
                    level as i32,
                )
            }
        })?;
        fb.width = (texture.width() >> level).max(1);
        fb.height = (texture.height() >> level).max(1);
        Ok(fb)
    }

    /// A framebuffer with no colour buffers whose depth attachment `attach` makes on `depth`.
    fn depth_only(
        gl: &Gl,
        depth: &Texture,
        attach: impl FnOnce(&glow::Context, glow::Texture),
    ) -> Result<Self> {
        Self::single(gl, depth, false, attach)
    }

    /// A framebuffer with the one attachment `attach` makes on `texture`: colour attachment 0
    /// (drawn to) when `color`, else a depth attachment (no colour buffers).
    fn single(
        gl: &Gl,
        texture: &Texture,
        color: bool,
        attach: impl FnOnce(&glow::Context, glow::Texture),
    ) -> Result<Self> {
        // SAFETY: object creation, and queries of the bound framebuffer.
        unsafe {
            let raw = gl.create_framebuffer().map_err(Error::Gl)?;
            let fb = Framebuffer {
                gl: gl.clone(),
                raw,
                width: texture.width(),
                height: texture.height(),
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(raw));
            attach(gl, texture.raw());
            if color {
                gl.draw_buffers(&[glow::COLOR_ATTACHMENT0]);
            } else {
                gl.draw_buffer(glow::NONE);
                gl.read_buffer(glow::NONE);
            }
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if status != glow::FRAMEBUFFER_COMPLETE {
                let what = if color {
                    "colour level framebuffer incomplete: the device cannot render to this format"
                } else {
                    "shadow map framebuffer incomplete"
                };
                return Err(Error::Gl(format!("{what} (0x{status:04x})")));
            }
            Ok(fb)
        }
    }

    /// Binds this framebuffer and clears what `what` lists, on every pixel and every bit
    /// whatever the previous draw left (no scissor; all colour, depth and stencil bits
    /// writable: glClear obeys both). The next draw's [`super::DrawState`] sets them again.
    pub fn clear(&self, what: &[Clear]) {
        self.bind();
        let gl = &self.gl;
        // SAFETY: state setters and clears of the bound framebuffer's attachments.
        unsafe {
            gl.disable(glow::SCISSOR_TEST);
            gl.color_mask(true, true, true, true);
            gl.depth_mask(true);
            gl.stencil_mask(0xff);
            for c in what {
                match *c {
                    Clear::Color(i, v) => gl.clear_buffer_f32_slice(glow::COLOR, i, &v),
                    Clear::ColorUint(i, v) => gl.clear_buffer_u32_slice(glow::COLOR, i, &v),
                    Clear::Depth(d) => gl.clear_buffer_f32_slice(glow::DEPTH, 0, &[d]),
                    Clear::DepthStencil(d, s) => {
                        gl.clear_buffer_depth_stencil(glow::DEPTH_STENCIL, 0, d, s)
                    }
                }
            }
        }
    }

    /// Binds this framebuffer for drawing and sets the viewport to its size.
    pub fn bind(&self) {
        // SAFETY: binding an object we own.
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, Some(self.raw));
            self.gl
                .viewport(0, 0, self.width as i32, self.height as i32);
        }
    }

    /// Reads colour attachment `index` back as tightly packed rows, bottom row first.
    /// `format`/`ty` as for `glReadPixels` (e.g. `RGBA`/`FLOAT`); `out` must be large enough.
    pub fn read(&self, index: u32, format: u32, ty: u32, out: &mut [u8]) {
        // SAFETY: reading into a slice the caller sized for width*height pixels of the format.
        unsafe {
            self.gl
                .bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.raw));
            self.gl.read_buffer(glow::COLOR_ATTACHMENT0 + index);
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.read_pixels(
                0,
                0,
                self.width as i32,
                self.height as i32,
                format,
                ty,
                glow::PixelPackData::Slice(Some(out)),
            );
            self.gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None);
        }
    }

    /// Reads the default framebuffer's back buffer (a window's, before it is swapped) as RGBA8,
    /// rows top-down.
    pub fn read_default(gl: &Gl, width: u32, height: u32) -> image::RgbaImage {
        let mut rows = vec![0u8; (width * height * 4) as usize];
        // SAFETY: reading into a slice sized for width*height RGBA8 pixels.
        unsafe {
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None);
            gl.read_buffer(glow::BACK);
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            gl.read_pixels(
                0,
                0,
                width as i32,
                height as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(Some(&mut rows)),
            );
        }
        let image = image::RgbaImage::from_raw(width, height, rows).expect("sized above");
        image::imageops::flip_vertical(&image)
    }

    /// Copies colour attachment 0 onto the default framebuffer (a window), scaled to
    /// `width` x `height` (nearest).
    pub fn blit_to_default(&self, width: u32, height: u32) {
        // SAFETY: framebuffer blit between our object and the default framebuffer.
        unsafe {
            self.gl
                .bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.raw));
            self.gl.read_buffer(glow::COLOR_ATTACHMENT0);
            self.gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, None);
            self.gl.disable(glow::SCISSOR_TEST);
            // The image is encoded already: no second sRGB encoding into the window.
            self.gl.disable(glow::FRAMEBUFFER_SRGB);
            self.gl.blit_framebuffer(
                0,
                0,
                self.width as i32,
                self.height as i32,
                0,
                0,
                width as i32,
                height as i32,
                glow::COLOR_BUFFER_BIT,
                glow::NEAREST,
            );
            self.gl.bind_framebuffer(glow::READ_FRAMEBUFFER, None);
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_framebuffer(self.raw) }
    }
}
