//! Texture maps on the CPU: PNG decoding (8- and 16-bit, grey/RGB/RGBA) with memory limits,
//! and constant values that stand in for a map.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Largest accepted image side, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Largest allocation the decoder may make for one image, in bytes.
pub const MAX_IMAGE_BYTES: u64 = 1 << 30;

/// Decoded pixels, rows top-down as stored in the file, tightly packed.
#[derive(Clone, Debug, PartialEq)]
pub enum Pixels {
    /// 8-bit, one channel.
    R8(Vec<u8>),
    /// 16-bit, one channel.
    R16(Vec<u16>),
    /// 8-bit RGB.
    Rgb8(Vec<u8>),
    /// 16-bit RGB.
    Rgb16(Vec<u16>),
}

/// A decoded image map.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageData {
    /// The file it came from, for messages.
    pub name: PathBuf,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The pixels.
    pub pixels: Pixels,
}

/// Which channels of a file a map uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channels {
    /// Red, green and blue (albedo, normal); alpha is ignored, grey is expanded.
    Rgb,
    /// The first channel only (metalness, roughness).
    First,
}

impl ImageData {
    /// Decodes PNG (or any format the `image` crate was built with) bytes, keeping 8 or 16 bits.
    pub fn decode(name: impl Into<PathBuf>, bytes: &[u8], channels: Channels) -> Result<Self> {
        let name = name.into();
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| Error::image(&name, e.to_string()))?;
        match reader.format() {
            Some(image::ImageFormat::Png) => {}
            None => {
                return Err(Error::image(
                    &name,
                    "is not a PNG image (unrecognised contents); re-export it as PNG",
                ))
            }
            Some(other) => {
                let kind = match other {
                    image::ImageFormat::Jpeg => "a JPEG image".to_string(),
                    image::ImageFormat::OpenExr => "an OpenEXR image".to_string(),
                    image::ImageFormat::Hdr => "a Radiance HDR image".to_string(),
                    other => format!(
                        "an image in the {} format",
                        other.extensions_str().first().unwrap_or(&"?")
                    ),
                };
                return Err(Error::image(
                    &name,
                    format!(
                        "is {kind}; texture maps are PNG files (8 or 16 bits): convert it to PNG"
                    ),
                ));
            }
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_IMAGE_SIDE);
        limits.max_image_height = Some(MAX_IMAGE_SIDE);
        limits.max_alloc = Some(MAX_IMAGE_BYTES);
        reader.limits(limits);
        let img = reader.decode().map_err(|e| {
            let hint = match e {
                image::ImageError::Limits(_) => format!(
                    "is too large to load ({e}); the limit is {MAX_IMAGE_SIDE}x{MAX_IMAGE_SIDE} and {} MiB: scale it down",
                    MAX_IMAGE_BYTES >> 20
                ),
                _ => format!("cannot be decoded: {e}. The file is corrupt or truncated; re-export it"),
            };
            Error::image(&name, hint)
        })?;
        let (width, height) = (img.width(), img.height());
        let sixteen = matches!(
            img.color(),
            image::ColorType::L16
                | image::ColorType::La16
                | image::ColorType::Rgb16
                | image::ColorType::Rgba16
        );
        let first_only = |v: Vec<u16>, stride: usize| -> Vec<u16> {
            v.chunks_exact(stride).map(|c| c[0]).collect()
        };
        let pixels = match (channels, sixteen) {
            (Channels::Rgb, false) => Pixels::Rgb8(img.into_rgb8().into_raw()),
            (Channels::Rgb, true) => Pixels::Rgb16(img.into_rgb16().into_raw()),
            (Channels::First, false) => {
                let rgba = img.into_rgba8().into_raw();
                Pixels::R8(rgba.chunks_exact(4).map(|c| c[0]).collect())
            }
            (Channels::First, true) => Pixels::R16(first_only(img.into_rgba16().into_raw(), 4)),
        };
        Ok(ImageData {
            name,
            width,
            height,
            pixels,
        })
    }

    /// The size and depth an image's header declares — (width, height, 16 bits) — without
    /// decoding it, or `None` when the header cannot be read (decoding then says why).
    pub fn peek(bytes: &[u8]) -> Option<(u32, u32, bool)> {
        use image::ImageDecoder;
        let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .ok()?;
        let decoder = reader.into_decoder().ok()?;
        let (w, h) = decoder.dimensions();
        let sixteen = matches!(
            decoder.color_type(),
            image::ColorType::L16
                | image::ColorType::La16
                | image::ColorType::Rgb16
                | image::ColorType::Rgba16
        );
        Some((w, h, sixteen))
    }

    /// Reads and decodes a file.
    pub fn load(path: &Path, channels: Channels) -> Result<Self> {
        let bytes =
            crate::input::read_limited(path, crate::input::MAX_IMAGE_FILE_BYTES, "an image")
                .map_err(|source| Error::Read {
                    path: path.to_path_buf(),
                    source,
                })?;
        Self::decode(path, &bytes, channels)
    }
}

/// An RGB map: an image, or one linear colour everywhere.
#[derive(Clone, Debug, PartialEq)]
pub enum ColorMap {
    /// A linear RGB value.
    Constant([f32; 3]),
    /// An image (albedo: sRGB-encoded; normal: linear, OpenGL +Y convention).
    Image(ImageData),
}

/// A one-channel map: an image, or one value everywhere.
#[derive(Clone, Debug, PartialEq)]
pub enum ScalarMap {
    /// A value in 0..=1.
    Constant(f32),
    /// An image; its first channel is used.
    Image(ImageData),
}

/// An object's four maps, as the metalness workflow of the paper defines them.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Base colour: the diffuse colour of a dielectric, the specular colour of a metal.
    pub albedo: ColorMap,
    /// Tangent-space normal map; `None` is flat.
    pub normal: Option<ImageData>,
    /// 0 dielectric … 1 metal.
    pub metalness: ScalarMap,
    /// Perceptual roughness 0 (mirror) … 1.
    pub roughness: ScalarMap,
    /// Ambient occlusion, 0 (closed) … 1 (open): scales the ambient term only, never the
    /// direct lights.
    pub occlusion: ScalarMap,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            albedo: ColorMap::Constant([0.5, 0.5, 0.5]),
            normal: None,
            metalness: ScalarMap::Constant(0.0),
            roughness: ScalarMap::Constant(0.5),
            occlusion: ScalarMap::Constant(1.0),
        }
    }
}

impl Material {
    /// Whether any map is an image (and so needs texture coordinates on the mesh).
    pub fn uses_images(&self) -> bool {
        matches!(self.albedo, ColorMap::Image(_))
            || self.normal.is_some()
            || matches!(self.metalness, ScalarMap::Image(_))
            || matches!(self.roughness, ScalarMap::Image(_))
            || matches!(self.occlusion, ScalarMap::Image(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(img: image::DynamicImage) -> Vec<u8> {
        let mut bytes = Vec::new();
        img.write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
        bytes
    }

    #[test]
    fn other_image_formats_are_named_not_called_corrupt() {
        let jpeg = b"\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00";
        let e = ImageData::decode("a.jpg", jpeg, Channels::Rgb).unwrap_err();
        assert!(
            e.to_string().contains("a JPEG image") && e.to_string().contains("PNG"),
            "{e}"
        );
        let mut exr = Vec::new();
        image::Rgba32FImage::from_pixel(2, 2, image::Rgba([0.5; 4]))
            .write_to(
                &mut std::io::Cursor::new(&mut exr),
                image::ImageFormat::OpenExr,
            )
            .unwrap();
        let e = ImageData::decode("a.exr", &exr, Channels::Rgb).unwrap_err();
        assert!(e.to_string().contains("an OpenEXR image"), "{e}");
    }

    #[test]
    fn sixteen_bit_maps_keep_sixteen_bits_and_the_first_channel() {
        let grey = png(image::DynamicImage::ImageLuma16(
            image::ImageBuffer::from_pixel(2, 2, image::Luma([40000u16])),
        ));
        let d = ImageData::decode("g16.png", &grey, Channels::First).unwrap();
        assert_eq!(d.pixels, Pixels::R16(vec![40000; 4]));
        let rgba = png(image::DynamicImage::ImageRgba16(
            image::ImageBuffer::from_pixel(1, 1, image::Rgba([1u16, 2, 3, 0])),
        ));
        assert_eq!(
            ImageData::decode("c.png", &rgba, Channels::First)
                .unwrap()
                .pixels,
            Pixels::R16(vec![1])
        );
        assert_eq!(
            ImageData::decode("c.png", &rgba, Channels::Rgb)
                .unwrap()
                .pixels,
            Pixels::Rgb16(vec![1, 2, 3])
        );
        // 8-bit RGBA: the first channel, alpha ignored.
        let rgba8 = png(image::DynamicImage::ImageRgba8(
            image::RgbaImage::from_pixel(1, 1, image::Rgba([9, 8, 7, 0])),
        ));
        assert_eq!(
            ImageData::decode("c8.png", &rgba8, Channels::First)
                .unwrap()
                .pixels,
            Pixels::R8(vec![9])
        );
        assert_eq!(
            ImageData::decode("c8.png", &rgba8, Channels::Rgb)
                .unwrap()
                .pixels,
            Pixels::Rgb8(vec![9, 8, 7])
        );
    }

    #[test]
    fn corrupt_and_oversized_images_are_errors() {
        let good = png(image::DynamicImage::ImageRgb8(image::RgbImage::from_pixel(
            8,
            8,
            image::Rgb([1, 2, 3]),
        )));
        let e = ImageData::decode("cut.png", &good[..good.len() - 20], Channels::Rgb).unwrap_err();
        assert!(
            e.to_string().starts_with("cut.png: cannot be decoded"),
            "{e}"
        );
        let e = ImageData::decode("x.png", b"hello", Channels::Rgb).unwrap_err();
        assert!(e.to_string().contains("not a PNG"), "{e}");
        // Wider than the limit: refused by the decoder's limits, before allocating.
        let huge = png(image::DynamicImage::ImageLuma8(image::GrayImage::new(
            MAX_IMAGE_SIDE + 1,
            1,
        )));
        let e = ImageData::decode("huge.png", &huge, Channels::Rgb)
            .unwrap_err()
            .to_string();
        assert!(e.contains("huge.png") && e.contains("too large"), "{e}");
    }
}
