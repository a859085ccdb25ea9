//! An environment's precomputed maps ([`Precomputed`]: what the environment pass computes once
//! per environment) and their entries in the disk cache: the key, the payload written from the
//! GPU's textures and read back into them.

use crate::cache::{self, Reader, Writer};
use crate::error::Result;
use crate::gl::{self, Gl, Texture, TextureDesc};
use crate::render::Programs;
use crate::scene::environment::{level_widths, EnvSource, Sun, LUT_SIDE, MAX_ENVIRONMENT_SIDE};

/// What an environment's precomputation gives: its maps on the GPU, and the power of two and
/// the sun of its inputs.
pub(super) struct Precomputed {
    /// The map's mip chain, of `map_levels` levels.
    pub map: Texture,
    pub map_levels: u32,
    pub irradiance: Texture,
    pub prefiltered: Texture,
    pub lut: Texture,
    /// The power of two the maps were divided by.
    pub scale: f32,
    /// The sun taken out of the map, if any.
    pub sun: Option<Sun>,
}

/// The kind of the disk cache's entries of [`Precomputed`].
pub(super) const CACHE_KIND: &str = "environment";

/// The cache's key of the precomputation of `source`: a map's texels or what a generated one
/// is generated from (generating the room takes longer than reading its entry), the shader
/// sources and the GL renderer (another driver draws the prefilter otherwise).
pub(super) fn cache_key(gl: &Gl, programs: &Programs, source: &EnvSource) -> u128 {
    let (version, renderer) = gl::describe(gl);
    let mut parts: Vec<&[u8]> = vec![
        CACHE_KIND.as_bytes(),
        version.as_bytes(),
        renderer.as_bytes(),
    ];
    for (name, text) in programs.shaders().files() {
        parts.extend([name.as_bytes(), text.as_bytes()]);
    }
    let (size, generated);
    match source {
        EnvSource::Map(image) => {
            size = [image.width, image.height].map(u32::to_le_bytes).concat();
            parts.extend([&size[..], bytemuck::cast_slice(&image.texels)]);
        }
        // The variant and its parameters (the build's own code generates them).
        other => {
            generated = format!("{other:?}, {} wide", other.width());
            parts.push(generated.as_bytes());
        }
    }
    cache::key(&parts)
}

/// Reads `texture`'s `levels` back as half floats, `components` a texel, into `w`.
fn write_levels(w: &mut Writer, texture: &Texture, levels: u32, rgba: bool) {
    let (format, components) = if rgba {
        (glow::RGBA, 4)
    } else {
        (glow::RGB, 3)
    };
    w.u32(texture.width()).u32(texture.height()).u32(levels);
    for level in 0..levels {
        w.u16s(&texture.read_level_half(level, format, components).0);
    }
}

/// Uploads what [`write_levels`] wrote, with its number of levels; `None` if it does not read
/// as such.
fn read_levels(gl: &Gl, r: &mut Reader, rgba: bool) -> Option<(u32, Result<Texture>)> {
    let (internal, format) = if rgba {
        (glow::RGBA16F, glow::RGBA)
    } else {
        (glow::RGB16F, glow::RGB)
    };
    let (width, height, levels) = (r.u32()?, r.u32()?, r.u32()?);
    let data: Vec<Vec<u16>> = (0..levels).map(|_| r.u16s()).collect::<Option<_>>()?;
    let slices: Vec<&[u16]> = data.iter().map(|d| d.as_slice()).collect();
    // A wrong length is the wrapper's error: caught here as a damaged entry.
    (levels > 0 && width <= MAX_ENVIRONMENT_SIDE && height <= MAX_ENVIRONMENT_SIDE).then(|| {
        (
            levels,
            Texture::new_half_levels(gl, internal, format, width, height, &slices),
        )
    })
}

impl Precomputed {
    /// The disk cache's entry: everything, the maps as the GPU holds them (half floats).
    pub(super) fn payload(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.f64(self.scale as f64);
        match self.sun {
            Some(sun) => {
                w.u32(1);
                for v in [sun.direction, sun.irradiance] {
                    w.f64(v.x).f64(v.y).f64(v.z);
                }
                w.f64(sun.radius)
            }
            None => w.u32(0),
        };
        write_levels(&mut w, &self.map, self.map_levels, false);
        write_levels(&mut w, &self.irradiance, 1, false);
        write_levels(
            &mut w,
            &self.prefiltered,
            level_widths(self.map.width()).len() as u32,
            true,
        );
        w.f32s(&self.lut.read_f32(glow::RG, 2));
        w.finish()
    }

    /// An entry [`Precomputed::payload`] wrote, uploaded; `None` (a warning) if it does not
    /// read as one, an error only for the GL's.
    pub(super) fn from_payload(gl: &Gl, payload: &[u8]) -> Result<Option<Precomputed>> {
        let parsed = (|| {
            let mut r = Reader::new(payload);
            let scale = r.f64()? as f32;
            let sun = match r.u32()? {
                0 => None,
                1 => {
                    let mut v = || Some(glam::DVec3::new(r.f64()?, r.f64()?, r.f64()?));
                    let (direction, irradiance) = (v()?, v()?);
                    Some(Sun {
                        direction,
                        irradiance,
                        radius: r.f64()?,
                    })
                }
                _ => return None,
            };
            let (map_levels, map) = read_levels(gl, &mut r, false)?;
            let irradiance = read_levels(gl, &mut r, false)?.1;
            let prefiltered = read_levels(gl, &mut r, true)?.1;
            let lut = r.f32s()?;
            (r.is_done() && lut.len() == LUT_SIDE * LUT_SIDE * 2).then_some((
                scale,
                sun,
                (map, map_levels),
                irradiance,
                prefiltered,
                lut,
            ))
        })();
        let Some((scale, sun, (map, map_levels), irradiance, prefiltered, lut)) = parsed else {
            log::warn!("cache: an environment entry does not read as one; computing it again");
            return Ok(None);
        };
        let (map, irradiance, prefiltered) = match (map, irradiance, prefiltered) {
            (Ok(m), Ok(i), Ok(p)) => (m, i, p),
            _ => {
                log::warn!("cache: an environment entry's maps do not fit; computing them again");
                return Ok(None);
            }
        };
        let lut = Texture::new(gl, lut_desc(), Some(bytemuck::cast_slice(&lut)))?;
        Ok(Some(Precomputed {
            map,
            map_levels,
            irradiance,
            prefiltered,
            lut,
            scale,
            sun,
        }))
    }
}

/// The split-sum table's texture.
pub(super) fn lut_desc() -> TextureDesc {
    let mut desc = TextureDesc::target(
        glow::RG32F,
        glow::RG,
        glow::FLOAT,
        LUT_SIDE as u32,
        LUT_SIDE as u32,
    );
    desc.filter = glow::LINEAR;
    desc
}
