//! Texture maps on the CPU: PNG decoding (8- and 16-bit, grey/RGB/RGBA) with memory limits,
//! and how a map is sampled.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    /// The pixels, shared by every material (and every texture upload) that uses the image.
    pub pixels: Arc<Pixels>,
    /// How the renderer samples it (repeat and trilinear unless a glTF sampler says otherwise).
    pub sampling: Sampling,
}

/// How texture coordinates outside 0..1 are treated, per axis (glTF sampler `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// Tile (OBJ maps, glTF's default).
    #[default]
    Repeat,
    /// Hold the edge texel.
    ClampToEdge,
    /// Tile, every other tile mirrored.
    MirroredRepeat,
}

/// A map's sampler: wrapping per axis and filtering.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampling {
    /// Along u (`wrapS`).
    pub wrap_u: Wrap,
    /// Along v (`wrapT`).
    pub wrap_v: Wrap,
    /// Magnified texels are blended (linear) rather than the nearest taken.
    pub mag_linear: bool,
    /// Minified: `Some(linear)` samples mipmaps blended (`true`, trilinear) or the nearest level;
    /// `None` samples the base level only, linearly (glTF's `LINEAR` / `NEAREST` minification).
    pub min_mipmaps: Option<bool>,
    /// Minified texels are blended (linear) rather than the nearest taken.
    pub min_linear: bool,
}

impl Default for Sampling {
    /// Repeat on both axes, trilinear.
    fn default() -> Self {
        Sampling {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag_linear: true,
            min_mipmaps: Some(true),
            min_linear: true,
        }
    }
}

/// Which channels of a file a map uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channels {
    /// Red, green and blue (albedo, normal); alpha is ignored, grey is expanded.
    Rgb,
    /// The first channel only (metalness, roughness).
    First,
    /// One channel: 0 red, 1 green, 2 blue, 3 alpha (1 where the file has none). glTF packs
    /// roughness in green, metalness in blue and coverage in alpha.
    Nth(u8),
}

impl ImageData {
    /// Decodes PNG bytes, keeping 8 or 16 bits; other formats are refused by name.
    pub fn decode(name: impl Into<PathBuf>, bytes: &[u8], channels: Channels) -> Result<Self> {
        Self::decode_formats(name.into(), bytes, channels, &[image::ImageFormat::Png])
    }

    /// Decodes PNG or JPEG bytes (glTF's two image formats).
    pub fn decode_png_or_jpeg(
        name: impl Into<PathBuf>,
        bytes: &[u8],
        channels: Channels,
    ) -> Result<Self> {
        use image::ImageFormat::{Jpeg, Png};
        Self::decode_formats(name.into(), bytes, channels, &[Png, Jpeg])
    }

    fn decode_formats(
        name: PathBuf,
        bytes: &[u8],
        channels: Channels,
        formats: &[image::ImageFormat],
    ) -> Result<Self> {
        let img = decode_file(&name, bytes, formats)?;
        Ok(Self::select(name, &img, channels))
    }

    /// `channels` of a decoded file, as a map named `name`.
    pub(crate) fn select(name: PathBuf, img: &image::DynamicImage, channels: Channels) -> Self {
        let (width, height) = (img.width(), img.height());
        let sixteen = matches!(
            img.color(),
            image::ColorType::L16
                | image::ColorType::La16
                | image::ColorType::Rgb16
                | image::ColorType::Rgba16
        );
        let nth = |n: usize| -> Pixels {
            if sixteen {
                let v = img.to_rgba16();
                Pixels::R16(v.as_raw().chunks_exact(4).map(|c| c[n]).collect())
            } else if let image::DynamicImage::ImageRgb8(rgb) = img {
                // The common case of glTF's packed maps: no RGBA copy first.
                Pixels::R8(match n {
                    0..=2 => rgb.as_raw().chunks_exact(3).map(|c| c[n]).collect(),
                    _ => vec![255; rgb.as_raw().len() / 3],
                })
            } else {
                let v = img.to_rgba8();
                Pixels::R8(v.as_raw().chunks_exact(4).map(|c| c[n]).collect())
            }
        };
        let pixels = match (channels, sixteen) {
            (Channels::Rgb, false) => match img {
                image::DynamicImage::ImageRgb8(rgb) => Pixels::Rgb8(rgb.as_raw().clone()),
                _ => Pixels::Rgb8(img.to_rgb8().into_raw()),
            },
            (Channels::Rgb, true) => Pixels::Rgb16(img.to_rgb16().into_raw()),
            (Channels::First, _) => nth(0),
            (Channels::Nth(n), _) => nth(n as usize & 3),
        };
        ImageData {
            name,
            width,
            height,
            pixels: Arc::new(pixels),
            sampling: Sampling::default(),
        }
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

/// Decodes an image file (one of `formats`) within the size and memory limits; errors name
/// `name` and say what to do.
pub(crate) fn decode_file(
    name: &Path,
    bytes: &[u8],
    formats: &[image::ImageFormat],
) -> Result<image::DynamicImage> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::image(name, e.to_string()))?;
    match reader.format() {
        Some(f) if formats.contains(&f) => {}
        None => {
            return Err(Error::image(
                name,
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
                name,
                format!("is {kind}; texture maps are PNG files (8 or 16 bits): convert it to PNG"),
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
        Error::image(name, hint)
    })?;
    Ok(img)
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
        assert_eq!(*d.pixels, Pixels::R16(vec![40000; 4]));
        let rgba = png(image::DynamicImage::ImageRgba16(
            image::ImageBuffer::from_pixel(1, 1, image::Rgba([1u16, 2, 3, 0])),
        ));
        assert_eq!(
            ImageData::decode("c.png", &rgba, Channels::First)
                .unwrap()
                .pixels
                .as_ref(),
            &Pixels::R16(vec![1])
        );
        assert_eq!(
            ImageData::decode("c.png", &rgba, Channels::Rgb)
                .unwrap()
                .pixels
                .as_ref(),
            &Pixels::Rgb16(vec![1, 2, 3])
        );
        // 8-bit RGBA: the first channel, alpha ignored.
        let rgba8 = png(image::DynamicImage::ImageRgba8(
            image::RgbaImage::from_pixel(1, 1, image::Rgba([9, 8, 7, 0])),
        ));
        assert_eq!(
            ImageData::decode("c8.png", &rgba8, Channels::First)
                .unwrap()
                .pixels
                .as_ref(),
            &Pixels::R8(vec![9])
        );
        assert_eq!(
            ImageData::decode("c8.png", &rgba8, Channels::Rgb)
                .unwrap()
                .pixels
                .as_ref(),
            &Pixels::Rgb8(vec![9, 8, 7])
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
