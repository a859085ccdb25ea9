//! An object's maps on the GPU: each image converted as its material says (glTF's factors,
//! the normal scale, sRGB) and uploaded with its mip chain, once per (image, conversion,
//! sampler) however many objects use it. A constant is a factor on a white map of the same
//! format, size class, mip chain and sampling as an 8-bit image of its kind: llvmpipe compiles
//! a program once per combination of the formats and samplers bound to it, so an object with
//! constants and one with images draw with the same compiled program (the cold start,
//! docs/performance.md), and the constant stays exact (1.0 × factor in float).

use crate::error::{Error, Result};
use crate::gl::{Gl, Texture, TextureDesc};
use crate::scene::{ColorMap, ImageData, Pixels, ScalarMap};
use glam::Vec3;
use std::collections::HashMap;
use std::rc::Rc;
use std::sync::Arc;

/// Textures made from images, each made once per (image, conversion, sampler): the primitives
/// of a glTF file that share an image share its texture.
#[derive(Default)]
pub(crate) struct Textures {
    made: HashMap<(*const Pixels, [u32; 4], crate::scene::Sampling), Rc<Texture>>,
    white: HashMap<u32, Rc<Texture>>,
}

/// A map and the factor the shader multiplies what it samples by: an image's texture and 1,
/// or a white texture and the constant.
pub(crate) type Factored<T> = (Rc<Texture>, T);

/// A 1x1 float texture holding a constant: exact, unfiltered values in the shader.
pub(crate) fn constant(gl: &Gl, internal: u32, format: u32, value: &[f32]) -> Result<Rc<Texture>> {
    let mut desc = TextureDesc::target(internal, format, glow::FLOAT, 1, 1);
    desc.wrap = glow::REPEAT;
    Ok(Rc::new(Texture::new(
        gl,
        desc,
        Some(bytemuck::cast_slice(value)),
    )?))
}

impl Textures {
    /// A scalar map, each value `v` uploaded as `a · v + b` (glTF's factors and strengths):
    /// an image's texture (factor 1), or a constant's white R8 map and its value.
    pub(crate) fn scalar(
        &mut self,
        gl: &Gl,
        map: &ScalarMap,
        a: f32,
        b: f32,
    ) -> Result<Factored<f32>> {
        match map {
            ScalarMap::Constant(v) => Ok((self.white(gl, glow::R8)?, a * v + b)),
            ScalarMap::Image(img) => Ok((self.image(gl, img, Map::Scalar(a, b))?, 1.0)),
        }
    }

    /// A colour map (sRGB-encoded when an image) times a linear `factor`: an image's texture
    /// (factor 1), or a constant's white SRGB8 map and its linear value.
    pub(crate) fn color(
        &mut self,
        gl: &Gl,
        map: &ColorMap,
        factor: [f32; 3],
    ) -> Result<Factored<Vec3>> {
        match map {
            ColorMap::Constant(c) => {
                let c = Vec3::from_array(std::array::from_fn(|k| c[k] * factor[k]));
                Ok((self.white(gl, glow::SRGB8)?, c))
            }
            ColorMap::Image(img) => Ok((self.image(gl, img, Map::Srgb(factor))?, Vec3::ONE)),
        }
    }

    /// A tangent-space normal map scaled by `scale`, with its strength (1); none: a white
    /// RGB8 map at strength 0, which the shader reads as the flat normal.
    pub(crate) fn normal(
        &mut self,
        gl: &Gl,
        map: Option<&ImageData>,
        scale: f32,
    ) -> Result<Factored<f32>> {
        match map {
            None => Ok((self.white(gl, glow::RGB8)?, 0.0)),
            Some(img) => Ok((self.image(gl, img, Map::Normal(scale))?, 1.0)),
        }
    }

    /// Emitted radiance: an image times `factor`, or a constant as a 1x1 float texture (the
    /// emissive pass's own program; its values may pass 1).
    pub(crate) fn emission(
        &mut self,
        gl: &Gl,
        map: &ColorMap,
        factor: [f32; 3],
    ) -> Result<Rc<Texture>> {
        match map {
            ColorMap::Constant(c) => {
                let c: [f32; 3] = std::array::from_fn(|k| c[k] * factor[k]);
                constant(gl, glow::RGBA32F, glow::RGBA, &[c[0], c[1], c[2], 1.0])
            }
            ColorMap::Image(img) => self.image(gl, img, Map::Srgb(factor)),
        }
    }

    /// A 2x2 white map of `internal` (SRGB8, RGB8 or R8) with its mip chain, trilinear and
    /// repeating: what an 8-bit image of its kind is to the sampler, holding exactly 1.
    fn white(&mut self, gl: &Gl, internal: u32) -> Result<Rc<Texture>> {
        if let Some(t) = self.white.get(&internal) {
            return Ok(t.clone());
        }
        let (format, n) = if internal == glow::R8 {
            (glow::RED, 1)
        } else {
            (glow::RGB, 3)
        };
        let desc = TextureDesc {
            internal_format: internal,
            width: 2,
            height: 2,
            format,
            ty: glow::UNSIGNED_BYTE,
            mipmaps: true,
            filter: glow::LINEAR,
            wrap: glow::REPEAT,
        };
        let t = Texture::new(gl, desc, Some(&vec![255u8; 4 * n]))?;
        apply_sampling(&t, &crate::scene::Sampling::default());
        let t = Rc::new(t);
        self.white.insert(internal, t.clone());
        Ok(t)
    }

    /// The texture of `img` converted as `map` says, uploaded the first time it is asked for.
    pub(crate) fn image(&mut self, gl: &Gl, img: &ImageData, map: Map) -> Result<Rc<Texture>> {
        let key = (Arc::as_ptr(&img.pixels), map.key(), img.sampling);
        if let Some(t) = self.made.get(&key) {
            return Ok(t.clone());
        }
        let t = Rc::new(upload(gl, img, map)?);
        self.made.insert(key, t.clone());
        Ok(t)
    }
}

/// What an image holds, and how its values are changed on the way up.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Map {
    /// sRGB-encoded colour, decoded to linear and multiplied per channel.
    Srgb([f32; 3]),
    /// A tangent-space normal map; x and y scaled by this, renormalised.
    Normal(f32),
    /// One channel, uploaded as `a · v + b`.
    Scalar(f32, f32),
}

impl Map {
    /// The conversion as bits, for [`Textures`]' key.
    fn key(self) -> [u32; 4] {
        match self {
            Map::Srgb([r, g, b]) => [0, r.to_bits(), g.to_bits(), b.to_bits()],
            Map::Normal(s) => [1, s.to_bits(), 0, 0],
            Map::Scalar(a, b) => [2, a.to_bits(), b.to_bits(), 0],
        }
    }
}

/// Uploads an image with mipmaps, sampled as its [`crate::scene::Sampling`] says (trilinear and
/// repeating unless a glTF sampler says otherwise). 8-bit images stay 8-bit on the GPU (SRGB8
/// for colour, RGB8 and R8 for the rest), their factors applied to the bytes; 16-bit ones, and
/// factors that leave 0..1, go up as half floats.
fn upload(gl: &Gl, img: &ImageData, map: Map) -> Result<Texture> {
    let start = std::time::Instant::now();
    let texture = match (map, img.pixels.as_ref()) {
        (Map::Srgb(f), Pixels::Rgb8(p)) if f.iter().all(|v| (0.0..=1.0).contains(v)) => {
            upload_bytes(gl, img, &scaled_srgb8(p, f), glow::SRGB8)
        }
        (Map::Srgb(f), _) => upload_scaled_srgb(gl, img, f),
        (Map::Normal(scale), Pixels::Rgb8(p)) => {
            let bytes = if scale == 1.0 {
                std::borrow::Cow::Borrowed(p)
            } else {
                std::borrow::Cow::Owned(scaled_normal8(p, scale))
            };
            upload_bytes(gl, img, &bytes, glow::RGB8)
        }
        (Map::Normal(scale), _) if scale != 1.0 => upload_scaled_normal(gl, img, scale),
        (Map::Scalar(a, b), Pixels::R8(p))
            if (0.0..=1.0).contains(&b) && (0.0..=1.0).contains(&(a + b)) =>
        {
            let bytes = if (a, b) == (1.0, 0.0) {
                std::borrow::Cow::Borrowed(p)
            } else {
                let lut: Vec<u8> = (0..=255)
                    .map(|v| {
                        ((a * v as f32 / 255.0 + b) * 255.0)
                            .round()
                            .clamp(0.0, 255.0) as u8
                    })
                    .collect();
                std::borrow::Cow::Owned(p.iter().map(|&v| lut[v as usize]).collect())
            };
            upload_bytes(gl, img, &bytes, glow::R8)
        }
        (Map::Scalar(a, b), _) if (a, b) != (1.0, 0.0) => upload_affine(gl, img, a, b),
        _ => upload_image(gl, img),
    }
    .map_err(|e| Error::image(&img.name, format!("cannot be uploaded: {e}")))?;
    apply_sampling(&texture, &img.sampling);
    log::trace!(
        "map {} ({}x{}) uploaded in {:.1} ms",
        img.name.display(),
        img.width,
        img.height,
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(texture)
}

/// sRGB bytes times a linear factor in 0..1, encoded back to the nearest sRGB byte.
fn scaled_srgb8(p: &[u8], f: [f32; 3]) -> std::borrow::Cow<'_, [u8]> {
    if f == [1.0; 3] {
        return std::borrow::Cow::Borrowed(p);
    }
    let luts: [Vec<u8>; 3] = std::array::from_fn(|k| {
        (0..=255)
            .map(|b| {
                let lin = crate::color::srgb_to_linear(b as f64 / 255.0) * f[k] as f64;
                (crate::color::linear_to_srgb(lin) * 255.0).round() as u8
            })
            .collect()
    });
    std::borrow::Cow::Owned(
        p.iter()
            .enumerate()
            .map(|(i, &b)| luts[i % 3][b as usize])
            .collect(),
    )
}

/// A tangent-space normal, encoded in 0..1, with x and y scaled and renormalised, encoded again.
fn scaled_normal(c: [f32; 3], scale: f32) -> [f32; 3] {
    let m = Vec3::new(
        (c[0] * 2.0 - 1.0) * scale,
        (c[1] * 2.0 - 1.0) * scale,
        c[2] * 2.0 - 1.0,
    );
    (m.try_normalize().unwrap_or(Vec3::Z) * 0.5 + 0.5).to_array()
}

/// An 8-bit normal map through [`scaled_normal`], encoded back to bytes.
fn scaled_normal8(p: &[u8], scale: f32) -> Vec<u8> {
    p.chunks_exact(3)
        .flat_map(|c| {
            scaled_normal([c[0], c[1], c[2]].map(|b| b as f32 / 255.0), scale)
                .map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8)
        })
        .collect()
}

/// Uploads 8-bit texels (rows top-down, as `img`'s) as `internal` (SRGB8, RGB8 or R8), with
/// mip levels box-filtered on the CPU (in linear light for SRGB8).
fn upload_bytes(gl: &Gl, img: &ImageData, bytes: &[u8], internal: u32) -> Result<Texture> {
    let (format, n) = if internal == glow::R8 {
        (glow::RED, 1)
    } else {
        (glow::RGB, 3)
    };
    Texture::new(
        gl,
        mipmapped(img, internal, format, glow::UNSIGNED_BYTE),
        Some(&crate::gl::flip_rows(bytes, img.width as usize * n)),
    )
}

/// A trilinear, repeating, mipmapped texture of `img`'s size.
fn mipmapped(img: &ImageData, internal: u32, format: u32, ty: u32) -> TextureDesc {
    TextureDesc {
        internal_format: internal,
        width: img.width,
        height: img.height,
        format,
        ty,
        mipmaps: true,
        filter: glow::LINEAR,
        wrap: glow::REPEAT,
    }
}

fn apply_sampling(texture: &Texture, s: &crate::scene::Sampling) {
    use crate::scene::Wrap;
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => glow::REPEAT,
        Wrap::ClampToEdge => glow::CLAMP_TO_EDGE,
        Wrap::MirroredRepeat => glow::MIRRORED_REPEAT,
    };
    let min = match (s.min_linear, s.min_mipmaps) {
        (false, None) => glow::NEAREST,
        (true, None) => glow::LINEAR,
        (false, Some(false)) => glow::NEAREST_MIPMAP_NEAREST,
        (true, Some(false)) => glow::LINEAR_MIPMAP_NEAREST,
        (false, Some(true)) => glow::NEAREST_MIPMAP_LINEAR,
        (true, Some(true)) => glow::LINEAR_MIPMAP_LINEAR,
    };
    let mag = if s.mag_linear {
        glow::LINEAR
    } else {
        glow::NEAREST
    };
    texture.set_sampling(min, mag, wrap(s.wrap_u), wrap(s.wrap_v));
}

/// The image's values as floats in 0..1 (rows top-down), with its channel count.
fn unit_floats(img: &ImageData) -> (Vec<f32>, usize) {
    match img.pixels.as_ref() {
        Pixels::R8(p) => (p.iter().map(|&v| v as f32 / 255.0).collect(), 1),
        Pixels::R16(p) => (p.iter().map(|&v| v as f32 / 65535.0).collect(), 1),
        Pixels::Rgb8(p) => (p.iter().map(|&v| v as f32 / 255.0).collect(), 3),
        Pixels::Rgb16(p) => (p.iter().map(|&v| v as f32 / 65535.0).collect(), 3),
    }
}

/// Uploads float values (rows top-down, `n` channels) as a half-float mipmapped texture.
fn upload_floats(gl: &Gl, img: &ImageData, values: &[f32], n: usize) -> Result<Texture> {
    let (internal, format) = if n == 1 {
        (glow::R16F, glow::RED)
    } else {
        (glow::RGB16F, glow::RGB)
    };
    let flipped = crate::gl::flip_rows(values, img.width as usize * n);
    Texture::new(
        gl,
        mipmapped(img, internal, format, glow::FLOAT),
        Some(bytemuck::cast_slice(&flipped)),
    )
}

fn upload_scaled_srgb(gl: &Gl, img: &ImageData, f: [f32; 3]) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    let lin: Vec<f32> = v
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            crate::color::srgb_to_linear(x as f64) as f32 * f[if n == 3 { i % 3 } else { 0 }]
        })
        .collect();
    upload_floats(gl, img, &lin, n)
}

fn upload_scaled_normal(gl: &Gl, img: &ImageData, scale: f32) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    if n != 3 {
        return upload_image(gl, img);
    }
    let out: Vec<f32> = v
        .chunks_exact(3)
        .flat_map(|c| scaled_normal([c[0], c[1], c[2]], scale))
        .collect();
    upload_floats(gl, img, &out, 3)
}

fn upload_affine(gl: &Gl, img: &ImageData, a: f32, b: f32) -> Result<Texture> {
    let (v, n) = unit_floats(img);
    let out: Vec<f32> = v.iter().map(|&x| a * x + b).collect();
    upload_floats(gl, img, &out, n)
}

/// An image's values as they are: 8-bit as bytes, 16-bit as 16-bit unorm. (16-bit colour never
/// comes here: no 16-bit sRGB format exists, so it is decoded on the CPU into floats.)
fn upload_image(gl: &Gl, img: &ImageData) -> Result<Texture> {
    let w = img.width as usize;
    match img.pixels.as_ref() {
        Pixels::Rgb8(p) => upload_bytes(gl, img, p, glow::RGB8),
        Pixels::R8(p) => upload_bytes(gl, img, p, glow::R8),
        Pixels::Rgb16(p) => Texture::new(
            gl,
            mipmapped(img, glow::RGB16, glow::RGB, glow::UNSIGNED_SHORT),
            Some(bytemuck::cast_slice(&crate::gl::flip_rows(p, w * 3))),
        ),
        Pixels::R16(p) => Texture::new(
            gl,
            mipmapped(img, glow::R16, glow::RED, glow::UNSIGNED_SHORT),
            Some(bytemuck::cast_slice(&crate::gl::flip_rows(p, w))),
        ),
    }
}
