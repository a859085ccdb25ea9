use super::mips::{components, half_level, half_level_u8};
use super::Gl;
use crate::error::{Error, Result};
use glow::HasContext;

/// How to allocate a 2D texture.
#[derive(Clone, Copy, Debug)]
pub struct TextureDesc {
    /// Sized internal format, e.g. `glow::RGBA32F`.
    pub internal_format: u32,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Pixel transfer format of the upload data, e.g. `glow::RGBA`.
    pub format: u32,
    /// Pixel transfer type of the upload data, e.g. `glow::FLOAT`.
    pub ty: u32,
    /// Allocate and fill a full mip chain, sampled trilinearly.
    pub mipmaps: bool,
    /// Filter for magnification and (without mipmaps) minification: `glow::LINEAR` or `glow::NEAREST`.
    pub filter: u32,
    /// Wrap mode for both axes.
    pub wrap: u32,
}

impl TextureDesc {
    /// A render target: no mipmaps, nearest filtering, clamped.
    pub fn target(internal_format: u32, format: u32, ty: u32, width: u32, height: u32) -> Self {
        TextureDesc {
            internal_format,
            width,
            height,
            format,
            ty,
            mipmaps: false,
            filter: glow::NEAREST,
            wrap: glow::CLAMP_TO_EDGE,
        }
    }
}

/// "creating a 1024x1024 RGBA32F texture (16 MiB)", for error messages.
fn describe(desc: &TextureDesc) -> String {
    let (name, bytes) = match desc.internal_format {
        glow::RGBA32F => ("RGBA32F", 16),
        glow::RGB32F => ("RGB32F", 12),
        glow::RGBA16F => ("RGBA16F", 8),
        glow::RGB16F => ("RGB16F", 6),
        glow::R32F => ("R32F", 4),
        glow::R16F => ("R16F", 2),
        glow::RGBA8 => ("RGBA8", 4),
        glow::SRGB8_ALPHA8 => ("SRGB8_ALPHA8", 4),
        glow::RGB8 => ("RGB8", 3),
        glow::SRGB8 => ("SRGB8", 3),
        glow::RGB16 => ("RGB16", 6),
        glow::R8 => ("R8", 1),
        glow::R16 => ("R16", 2),
        glow::DEPTH24_STENCIL8 => ("DEPTH24_STENCIL8", 4),
        glow::DEPTH_COMPONENT32F => ("DEPTH_COMPONENT32F", 4),
        _ => ("", 4),
    };
    let mut total = desc.width as u64 * desc.height as u64 * bytes;
    if desc.mipmaps {
        total = total * 4 / 3;
    }
    format!(
        "creating a {}x{} {name} texture ({} MiB)",
        desc.width,
        desc.height,
        total.div_ceil(1 << 20)
    )
}

/// Refuses a texture side of 0 or past the device's largest.
fn check_size(gl: &Gl, width: u32, height: u32) -> Result<()> {
    // SAFETY: a query of the current context.
    let max = unsafe { gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE) } as u32;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(Error::Gl(format!(
            "texture of {width}x{height} is outside this device's range 1..={max}"
        )));
    }
    Ok(())
}

/// An owned `GL_TEXTURE_2D` (or, from [`Texture::new_cube_depth`], `GL_TEXTURE_CUBE_MAP`).
pub struct Texture {
    gl: Gl,
    raw: glow::Texture,
    desc: TextureDesc,
    target: u32,
}

impl Texture {
    /// Allocates a texture, optionally filled with `data` (rows bottom-up, tightly packed).
    pub fn new(gl: &Gl, desc: TextureDesc, data: Option<&[u8]>) -> Result<Self> {
        check_size(gl, desc.width, desc.height)?;
        // SAFETY: plain object creation and upload on the current context; `data` outlives the call
        // and its length was checked by the caller against the format.
        unsafe {
            let raw = gl.create_texture().map_err(Error::Gl)?;
            gl.bind_texture(glow::TEXTURE_2D, Some(raw));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                desc.internal_format as i32,
                desc.width as i32,
                desc.height as i32,
                0,
                desc.format,
                desc.ty,
                glow::PixelUnpackData::Slice(data),
            );
            let min = if desc.mipmaps {
                glow::LINEAR_MIPMAP_LINEAR
            } else {
                desc.filter
            };
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, min as i32);
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAG_FILTER,
                desc.filter as i32,
            );
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_S, desc.wrap as i32);
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_WRAP_T, desc.wrap as i32);
            if desc.mipmaps {
                match data {
                    // Box-filtered on the CPU: llvmpipe's glGenerateMipmap compiles a blit
                    // shader for each new format, ~90 ms apiece at start-up (measured on the
                    // default scene's first three maps).
                    Some(bytes) => {
                        let (mut level, mut w, mut h) = (1, desc.width, desc.height);
                        let mut current = std::borrow::Cow::Borrowed(bytes);
                        let srgb = match desc.internal_format {
                            glow::SRGB8 | glow::SRGB8_ALPHA8 => Some(3),
                            _ => None,
                        };
                        while w > 1 || h > 1 {
                            let (next, nw, nh) = match srgb {
                                Some(n) => {
                                    half_level_u8(&current, w, h, components(desc.format), Some(n))
                                }
                                None => half_level(&current, w, h, desc.format, desc.ty),
                            };
                            gl.tex_image_2d(
                                glow::TEXTURE_2D,
                                level,
                                desc.internal_format as i32,
                                nw as i32,
                                nh as i32,
                                0,
                                desc.format,
                                desc.ty,
                                glow::PixelUnpackData::Slice(Some(&next)),
                            );
                            (current, w, h, level) = (next.into(), nw, nh, level + 1);
                        }
                    }
                    None => gl.generate_mipmap(glow::TEXTURE_2D),
                }
            } else {
                gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAX_LEVEL, 0);
            }
            gl.bind_texture(glow::TEXTURE_2D, None);
            let texture = Texture {
                gl: gl.clone(),
                raw,
                desc,
                target: glow::TEXTURE_2D,
            };
            super::check_error(gl, &describe(&desc))?;
            Ok(texture)
        }
    }

    /// Sets the filters and per-axis wrap modes (a glTF sampler's): `min` may be a mipmap
    /// filter only when the texture was made with mipmaps.
    pub fn set_sampling(&self, min: u32, mag: u32, wrap_s: u32, wrap_t: u32) {
        // SAFETY: parameters of a texture this object owns, on the current context.
        unsafe {
            self.gl.bind_texture(self.target, Some(self.raw));
            self.gl
                .tex_parameter_i32(self.target, glow::TEXTURE_MIN_FILTER, min as i32);
            self.gl
                .tex_parameter_i32(self.target, glow::TEXTURE_MAG_FILTER, mag as i32);
            self.gl
                .tex_parameter_i32(self.target, glow::TEXTURE_WRAP_S, wrap_s as i32);
            self.gl
                .tex_parameter_i32(self.target, glow::TEXTURE_WRAP_T, wrap_t as i32);
            self.gl.bind_texture(self.target, None);
        }
    }

    /// An unallocated DEPTH_COMPONENT32F texture object of side `size` for `target`.
    /// Owns `raw`, a texture of `target` made as `desc` says (e.g. a multisampled one).
    pub(super) fn wrap(gl: &Gl, raw: glow::Texture, desc: TextureDesc, target: u32) -> Self {
        Texture {
            gl: gl.clone(),
            raw,
            desc,
            target,
        }
    }

    fn depth_shell(gl: &Gl, size: u32, target: u32) -> Result<Self> {
        // SAFETY: object creation only.
        let raw = unsafe { gl.create_texture() }.map_err(Error::Gl)?;
        Ok(Texture {
            gl: gl.clone(),
            raw,
            desc: TextureDesc::target(
                glow::DEPTH_COMPONENT32F,
                glow::DEPTH_COMPONENT,
                glow::FLOAT,
                size,
                size,
            ),
            target,
        })
    }

    /// A cube map of six `size`² DEPTH_COMPONENT32F faces, for omnidirectional shadows,
    /// sampled with hardware comparison (`samplerCubeShadow`, `LEQUAL`, bilinear).
    pub fn new_cube_depth(gl: &Gl, size: u32) -> Result<Self> {
        // SAFETY: object creation and allocation of six faces with no data.
        unsafe {
            let texture = Self::depth_shell(gl, size, glow::TEXTURE_CUBE_MAP)?;
            let raw = texture.raw;
            gl.bind_texture(glow::TEXTURE_CUBE_MAP, Some(raw));
            for face in 0..6 {
                gl.tex_image_2d(
                    glow::TEXTURE_CUBE_MAP_POSITIVE_X + face,
                    0,
                    glow::DEPTH_COMPONENT32F as i32,
                    size as i32,
                    size as i32,
                    0,
                    glow::DEPTH_COMPONENT,
                    glow::FLOAT,
                    glow::PixelUnpackData::Slice(None),
                );
            }
            let t = glow::TEXTURE_CUBE_MAP;
            compare_params(gl, t, glow::CLAMP_TO_EDGE);
            gl.bind_texture(t, None);
            super::check_error(gl, "creating a cube depth map")?;
            Ok(texture)
        }
    }

    /// A `size`² x `layers` DEPTH_COMPONENT32F array, sampled with hardware comparison
    /// (`sampler2DArrayShadow`, `LEQUAL`, bilinear) and a border of depth 1 (lit).
    pub fn new_depth_array(gl: &Gl, size: u32, layers: u32) -> Result<Self> {
        // SAFETY: object creation and allocation with no data.
        unsafe {
            let texture = Self::depth_shell(gl, size, glow::TEXTURE_2D_ARRAY)?;
            let raw = texture.raw;
            let t = glow::TEXTURE_2D_ARRAY;
            gl.bind_texture(t, Some(raw));
            gl.tex_image_3d(
                t,
                0,
                glow::DEPTH_COMPONENT32F as i32,
                size as i32,
                size as i32,
                layers as i32,
                0,
                glow::DEPTH_COMPONENT,
                glow::FLOAT,
                glow::PixelUnpackData::Slice(None),
            );
            compare_params(gl, t, glow::CLAMP_TO_BORDER);
            gl.bind_texture(t, None);
            super::check_error(gl, "creating a shadow map array")?;
            Ok(texture)
        }
    }

    /// A half-float 2D texture with explicit mip levels (the environment's maps): level i
    /// `width >> i` x `height >> i`, each uploaded from its floats (`format`: `RGB` or `RGBA`,
    /// rows in order) or left to be rendered into ([`super::Framebuffer::color_level`]);
    /// trilinear between the levels given (no more are needed), repeating across, clamped down.
    pub fn new_float_levels(
        gl: &Gl,
        internal_format: u32,
        format: u32,
        width: u32,
        height: u32,
        levels: &[Option<&[f32]>],
    ) -> Result<Self> {
        let bytes: Vec<Option<&[u8]>> =
            levels.iter().map(|l| l.map(bytemuck::cast_slice)).collect();
        Self::new_levels(
            gl,
            (internal_format, format, glow::FLOAT),
            width,
            height,
            &bytes,
        )
    }

    /// [`Texture::new_float_levels`] uploaded from half floats (their bits, as
    /// [`Texture::read_level_half`] gives them back): the same texels, bit for bit.
    pub fn new_half_levels(
        gl: &Gl,
        internal_format: u32,
        format: u32,
        width: u32,
        height: u32,
        levels: &[&[u16]],
    ) -> Result<Self> {
        let bytes: Vec<Option<&[u8]>> = levels
            .iter()
            .map(|l| Some(bytemuck::cast_slice(l)))
            .collect();
        Self::new_levels(
            gl,
            (internal_format, format, glow::HALF_FLOAT),
            width,
            height,
            &bytes,
        )
    }

    /// The two above: `formats` is (internal format, format, type), `levels` the bytes.
    fn new_levels(
        gl: &Gl,
        (internal_format, format, ty): (u32, u32, u32),
        width: u32,
        height: u32,
        levels: &[Option<&[u8]>],
    ) -> Result<Self> {
        let mut desc = TextureDesc::target(internal_format, format, ty, width, height);
        desc.filter = glow::LINEAR;
        desc.mipmaps = levels.len() > 1;
        let comps = if format == glow::RGB { 3 } else { 4 };
        let size = if ty == glow::HALF_FLOAT { 2 } else { 4 };
        check_size(gl, width, height)?;
        if levels.is_empty() {
            return Err(Error::Gl("a texture needs at least one level".into()));
        }
        for (i, data) in levels.iter().enumerate() {
            let (w, h) = ((width >> i).max(1), (height >> i).max(1));
            if data.is_some_and(|d| d.len() != (w * h) as usize * comps * size) {
                return Err(Error::Gl(format!("level {i} data does not fit {w}x{h}")));
            }
        }
        // SAFETY: object creation and uploads of `levels`, which outlive the call; their
        // lengths were checked against the sizes above.
        unsafe {
            let raw = gl.create_texture().map_err(Error::Gl)?;
            let t = glow::TEXTURE_2D;
            gl.bind_texture(t, Some(raw));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            for (i, data) in levels.iter().enumerate() {
                gl.tex_image_2d(
                    t,
                    i as i32,
                    internal_format as i32,
                    (width >> i).max(1) as i32,
                    (height >> i).max(1) as i32,
                    0,
                    format,
                    ty,
                    glow::PixelUnpackData::Slice(*data),
                );
            }
            let min = if desc.mipmaps {
                glow::LINEAR_MIPMAP_LINEAR
            } else {
                glow::LINEAR
            };
            gl.tex_parameter_i32(t, glow::TEXTURE_MIN_FILTER, min as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_MAG_FILTER, glow::LINEAR as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_WRAP_S, glow::REPEAT as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE as i32);
            gl.tex_parameter_i32(t, glow::TEXTURE_MAX_LEVEL, levels.len() as i32 - 1);
            gl.bind_texture(t, None);
            let texture = Texture {
                gl: gl.clone(),
                raw,
                desc,
                target: t,
            };
            super::check_error(gl, &describe(&desc))?;
            Ok(texture)
        }
    }

    /// The GL target: `TEXTURE_2D` or `TEXTURE_CUBE_MAP`.
    pub fn target(&self) -> u32 {
        self.target
    }

    /// Reads level 0 of a 2D texture back as floats, `components` per texel of `format`
    /// (e.g. `glow::RED`, 1), rows bottom-up.
    pub fn read_f32(&self, format: u32, components: usize) -> Vec<f32> {
        let mut out = vec![0f32; self.desc.width as usize * self.desc.height as usize * components];
        // SAFETY: reading level 0 into a slice sized for it.
        unsafe {
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.raw));
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.get_tex_image(
                glow::TEXTURE_2D,
                0,
                format,
                glow::FLOAT,
                glow::PixelPackData::Slice(Some(bytemuck::cast_slice_mut(&mut out))),
            );
            self.gl.bind_texture(glow::TEXTURE_2D, None);
        }
        out
    }

    /// Reads mip level `level` of a 2D texture back as bytes (`format` with `components` a
    /// texel, UNSIGNED_BYTE), rows bottom-up; with its size.
    pub fn read_level_u8(&self, level: u32, format: u32, components: usize) -> (Vec<u8>, u32, u32) {
        self.read_level(level, (format, glow::UNSIGNED_BYTE), components)
    }

    /// Reads mip level `level` of a half-float 2D texture back as the halves' bits (`format`
    /// with `components` a texel), rows bottom-up; with its size.
    pub fn read_level_half(
        &self,
        level: u32,
        format: u32,
        components: usize,
    ) -> (Vec<u16>, u32, u32) {
        self.read_level(level, (format, glow::HALF_FLOAT), components)
    }

    /// The two above: `T` is the size of `ty`.
    fn read_level<T: bytemuck::Pod + Default>(
        &self,
        level: u32,
        (format, ty): (u32, u32),
        components: usize,
    ) -> (Vec<T>, u32, u32) {
        let (w, h) = (
            (self.desc.width >> level).max(1),
            (self.desc.height >> level).max(1),
        );
        let mut out = vec![T::default(); w as usize * h as usize * components];
        // SAFETY: reading one level into a slice sized for it (`T` is `ty`'s size).
        unsafe {
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.raw));
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.get_tex_image(
                glow::TEXTURE_2D,
                level as i32,
                format,
                ty,
                glow::PixelPackData::Slice(Some(bytemuck::cast_slice_mut(&mut out))),
            );
            self.gl.bind_texture(glow::TEXTURE_2D, None);
        }
        (out, w, h)
    }

    /// Replaces the mip levels above 0 by the driver's (`glGenerateMipmap`), for comparing its
    /// chain with [`half_level`]'s.
    pub fn generate_mipmaps_on_gpu(&self) {
        // SAFETY: a texture we own, on the current context.
        unsafe {
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.raw));
            self.gl.generate_mipmap(glow::TEXTURE_2D);
            self.gl.bind_texture(glow::TEXTURE_2D, None);
        }
    }

    /// Binds this texture to texture unit `unit`.
    pub fn bind(&self, unit: u32) {
        // SAFETY: binding an object we own.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(self.target, Some(self.raw));
        }
    }

    /// The raw GL name, for framebuffer attachment.
    pub fn raw(&self) -> glow::Texture {
        self.raw
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.desc.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.desc.height
    }
}

/// Sets, on the texture bound to `target`: hardware depth comparison (`LEQUAL`), bilinear
/// filtering (2x2 PCF on most drivers), one mip level, and `wrap` on every axis — with
/// `CLAMP_TO_BORDER`, a border of depth 1, so that points outside the map read as lit.
///
/// # Safety
/// A texture must be bound to `target` on the current context.
unsafe fn compare_params(gl: &glow::Context, target: u32, wrap: u32) {
    gl.tex_parameter_i32(
        target,
        glow::TEXTURE_COMPARE_MODE,
        glow::COMPARE_REF_TO_TEXTURE as i32,
    );
    gl.tex_parameter_i32(target, glow::TEXTURE_COMPARE_FUNC, glow::LEQUAL as i32);
    gl.tex_parameter_i32(target, glow::TEXTURE_MIN_FILTER, glow::LINEAR as i32);
    gl.tex_parameter_i32(target, glow::TEXTURE_MAG_FILTER, glow::LINEAR as i32);
    for w in [
        glow::TEXTURE_WRAP_S,
        glow::TEXTURE_WRAP_T,
        glow::TEXTURE_WRAP_R,
    ] {
        gl.tex_parameter_i32(target, w, wrap as i32);
    }
    if wrap == glow::CLAMP_TO_BORDER {
        gl.tex_parameter_f32_slice(target, glow::TEXTURE_BORDER_COLOR, &[1.0, 1.0, 1.0, 1.0]);
    }
    gl.tex_parameter_i32(target, glow::TEXTURE_MAX_LEVEL, 0);
}

impl Drop for Texture {
    fn drop(&mut self) {
        // SAFETY: deleting the object we own, once.
        unsafe { self.gl.delete_texture(self.raw) }
    }
}
