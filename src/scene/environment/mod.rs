//! Light from an environment (beyond the paper): an equirectangular radiance map — loaded
//! (Radiance `.hdr`, OpenEXR) or generated (a studio of soft boxes, Preetham's sky, a uniform
//! colour) — and what the environment pass needs of it, precomputed here on the CPU: its sun,
//! taken out and lit apart; the map's mip chain; its irradiance, convolved from every texel;
//! the CPU mirror of its radiance prefiltered by the paper's GGX lobe (a chain of levels
//! twice as rough as they halve, by filtered importance sampling) and of the split-sum table
//! (Karis 2013) of the paper's specular BRDF, which the GPU draws.
//!
//! Orientation: for a direction d = (x, y, z), Y up, the map's centre column is −Z, u grows
//! towards +X, u = 0.5 + atan2(x, −z) / 2π, and the top row is +Y, v = acos(y) / π.
//! `rotation` turns the environment about +Y, counter-clockwise seen from above.

use crate::error::{Error, Result};
use glam::{DVec3, Vec3};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

mod chain;
mod irradiance;
mod levels;
mod sun;

pub use chain::*;
pub use irradiance::*;
pub use levels::*;
pub use sun::*;

/// The largest map side accepted, in pixels.
pub const MAX_ENVIRONMENT_SIDE: u32 = 8192;
/// The largest radiance a map's texel may hold (times its intensity): ten thousand times the
/// brightest sun of a real HDRI, and far from where the shading's products overflow `f32`.
pub const MAX_RADIANCE: f64 = 1e12;
/// The largest `intensity` an environment takes (times [`MAX_RADIANCE`], still far from where
/// `f32` overflows).
pub const MAX_INTENSITY: f64 = 1e4;
/// The GPU keeps the maps as half floats (largest 65504) divided by a power of two that brings
/// the brightest texel under this: a sun of 10⁶ keeps all its energy and its 11-bit precision.
pub const HALF_FLOAT_CEILING: f64 = 16384.0;
/// The roughness of the prefiltered level the `blur` background shows.
pub const BLUR_ROUGHNESS: f32 = 0.4;

/// An equirectangular radiance map, linear RGB, rows top-down.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvImage {
    /// Where it came from, for messages.
    pub name: PathBuf,
    /// Width (twice the height).
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Radiance per texel.
    pub texels: Vec<[f32; 3]>,
}

/// Where the environment's light comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvSource {
    /// An equirectangular map.
    Map(EnvImage),
    /// A dark room with soft-box panels: a bright one above-front, two dimmer at the sides.
    Studio,
    /// A light grey room lit by six panels (the viewer look's neutral light, after the "room
    /// environment" of model-viewer and three.js): a white diffuse surface facing up or
    /// towards the front comes out near 1.
    Room,
    /// Preetham et al.'s analytic clear sky over a grey ground, with a sun disc
    /// ([`super::sky`]).
    Sky {
        /// Unit direction towards the sun.
        sun: Vec3,
        /// Haze: 2 (very clear) to 10.
        turbidity: f32,
    },
    /// The same radiance from every direction (the white-furnace test's).
    Uniform([f32; 3]),
}

/// What lights the background where no object is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvBackground {
    /// The map itself, sharp.
    #[default]
    Map,
    /// The map blurred: the prefiltered radiance at roughness [`BLUR_ROUGHNESS`].
    Blur,
    /// The scene's flat ambient colour.
    Ambient,
}

/// An environment and how it is used.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// The radiance.
    pub source: EnvSource,
    /// Multiplier of the radiance.
    pub intensity: f32,
    /// Degrees about +Y, counter-clockwise seen from above.
    pub rotation_deg: f32,
    /// The background.
    pub background: EnvBackground,
    /// Keep the flat ambient term as well (by default the environment's diffuse replaces it).
    pub keep_ambient: bool,
    /// Scale the specular light by a specular occlusion derived from the AO (Lagarde & de
    /// Rousiers 2014) instead of by the AO itself.
    pub specular_occlusion: bool,
    /// Add the energy that single-scattering GGX loses at high roughness (Fdez-Agüera 2019).
    pub energy_compensation: bool,
}

impl Environment {
    /// `source` at intensity 1, unrotated, as the background, replacing the ambient term,
    /// neither specular occlusion nor energy compensation.
    pub fn new(source: EnvSource) -> Self {
        Environment {
            source,
            intensity: 1.0,
            rotation_deg: 0.0,
            background: EnvBackground::Map,
            keep_ambient: false,
            specular_occlusion: false,
            energy_compensation: false,
        }
    }
}

/// The map's (u, v) in 0..1 for direction `d` (unit), as the module says.
pub fn direction_to_uv(d: DVec3) -> (f64, f64) {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// The direction of the map's (u, v).
pub fn uv_to_direction(u: f64, v: f64) -> DVec3 {
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = v * PI;
    DVec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        -theta.sin() * phi.cos(),
    )
}

/// Turns a world direction into the environment's frame (undoes `rotation`).
pub fn into_environment(d: DVec3, rotation_deg: f64) -> DVec3 {
    let (s, c) = (-rotation_deg).to_radians().sin_cos();
    DVec3::new(c * d.x + s * d.z, d.y, -s * d.x + c * d.z)
}

impl EnvImage {
    /// Bilinear radiance in direction `d` (the environment's frame), wrapping in u.
    pub fn sample(&self, d: DVec3) -> DVec3 {
        let (u, v) = direction_to_uv(d.normalize());
        let (w, h) = (self.width as f64, self.height as f64);
        let x = u * w - 0.5;
        let y = (v * h - 0.5).clamp(0.0, h - 1.0);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |xi: f64, yi: f64| {
            let xi = (xi as i64).rem_euclid(self.width as i64) as usize;
            let yi = (yi as i64).clamp(0, self.height as i64 - 1) as usize;
            rgb(self.texels[yi * self.width as usize + xi])
        };
        let top = at(x0, y0) * (1.0 - fx) + at(x0 + 1.0, y0) * fx;
        let bottom = at(x0, y0 + 1.0) * (1.0 - fx) + at(x0 + 1.0, y0 + 1.0) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// A map of `width` x `width/2` filled from `radiance(direction)`.
    pub fn from_fn(name: &str, width: u32, radiance: impl Fn(DVec3) -> DVec3) -> Self {
        let height = width / 2;
        let mut texels = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let r = radiance(texel_direction(
                    x as usize,
                    y as usize,
                    width as usize,
                    height as usize,
                ));
                texels.push([r.x as f32, r.y as f32, r.z as f32]);
            }
        }
        EnvImage {
            name: PathBuf::from(name),
            width,
            height,
            texels,
        }
    }

    /// Decodes a Radiance `.hdr` or OpenEXR file's bytes: 2:1, within the size limit.
    pub fn decode(name: &Path, bytes: &[u8]) -> Result<Self> {
        let bad = |m: String| Error::image(name, m);
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(e.to_string()))?;
        match reader.format() {
            Some(image::ImageFormat::Hdr) | Some(image::ImageFormat::OpenExr) => {}
            _ => {
                return Err(bad(
                    "is not a Radiance .hdr or OpenEXR image: an environment map is linear \
                     HDR radiance; convert it to .hdr or .exr"
                        .into(),
                ))
            }
        }
        // The header's size first: a map past the limit is refused before anything is
        // allocated for it.
        if let Ok((w, h)) = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(e.to_string()))?
            .into_dimensions()
        {
            if w > MAX_ENVIRONMENT_SIDE || h > MAX_ENVIRONMENT_SIDE {
                return Err(bad(format!(
                    "is {w}x{h}: an environment map may be at most {MAX_ENVIRONMENT_SIDE} wide \
                     (downscale it, e.g. to 2048x1024: the light it gives needs no more)"
                )));
            }
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_ENVIRONMENT_SIDE);
        limits.max_image_height = Some(MAX_ENVIRONMENT_SIDE);
        limits.max_alloc = Some(1 << 30);
        reader.limits(limits);
        let img = reader
            .decode()
            .map_err(|e| bad(format!("cannot be decoded as an environment map: {e}")))?
            .into_rgb32f();
        let (width, height) = img.dimensions();
        if width != 2 * height {
            return Err(bad(format!(
                "is {width}x{height}; an equirectangular environment map is twice as wide as high"
            )));
        }
        let texels = img.pixels().map(|p| p.0).collect::<Vec<_>>();
        if let Some(i) = texels
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0))
        {
            let (x, y) = (i as u32 % width, i as u32 / width);
            return Err(bad(format!(
                "holds a negative or non-finite radiance at pixel ({x}, {y}); an environment \
                 map's radiance is finite and at least 0"
            )));
        }
        if let Some(i) = texels
            .iter()
            .position(|t| t.iter().any(|c| *c as f64 > MAX_RADIANCE))
        {
            let (x, y) = (i as u32 % width, i as u32 / width);
            return Err(bad(format!(
                "holds a radiance of {:e} at pixel ({x}, {y}), past the {MAX_RADIANCE:e} \
                 pbr-gl takes (the sun of a real sky is 1e5 to 1e7): is the map in the units \
                 you think? Scale it down and raise `intensity` instead",
                texels[i].iter().fold(0f32, |m, c| m.max(*c))
            )));
        }
        Ok(EnvImage {
            name: name.to_path_buf(),
            width,
            height,
            texels,
        })
    }

    /// A box-filtered copy `width` x `width / 2` (the same if not narrower): each texel the
    /// mean of the source texels whose centres fall inside it (any ratio, not only integers).
    pub fn downsampled(&self, width: u32) -> EnvImage {
        if width >= self.width {
            return self.clone();
        }
        let height = (width / 2).max(1);
        let span = |i: u32, n: u32, of: u32| {
            let lo = (i as u64 * of as u64 / n as u64) as usize;
            let hi = ((i as u64 + 1) * of as u64 / n as u64) as usize;
            lo..hi.max(lo + 1)
        };
        let mut texels = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            let rows = span(y, height, self.height);
            for x in 0..width {
                let cols = span(x, width, self.width);
                let mut sum = [0f64; 3];
                for j in rows.clone() {
                    for i in cols.clone() {
                        let t = self.texels[j * self.width as usize + i];
                        for c in 0..3 {
                            sum[c] += t[c] as f64;
                        }
                    }
                }
                let n = (rows.len() * cols.len()) as f64;
                texels.push(sum.map(|v| (v / n) as f32));
            }
        }
        EnvImage {
            name: self.name.clone(),
            width,
            height,
            texels,
        }
    }
}

impl EnvSource {
    /// The width the precomputation generates this source at (a map's own for a map): 1024,
    /// and 256 for the room, whose panels and walls are smooth enough for it (1.4° a texel)
    /// and which the viewer look prefilters at every start (~0.1 s on llvmpipe at 256, ~0.6 s
    /// at 1024).
    pub fn width(&self) -> u32 {
        match self {
            EnvSource::Map(img) => img.width,
            EnvSource::Room => 256,
            _ => 1024,
        }
    }

    /// The equirectangular map of this source (generated ones at `width`).
    pub fn image(&self, width: u32) -> EnvImage {
        match self {
            EnvSource::Map(img) => img.clone(),
            EnvSource::Uniform(c) => {
                let c = Vec3::from_array(*c).as_dvec3();
                EnvImage::from_fn("uniform", width, |_| c)
            }
            EnvSource::Studio => EnvImage::from_fn("studio", width, studio),
            // 4 x 4 samples a texel: the panels' edges antialiased.
            EnvSource::Room => EnvImage::from_fn("room", width * 4, room).downsampled(width),
            EnvSource::Sky { sun, turbidity } => {
                let sun = sun.as_dvec3().normalize();
                let t = *turbidity as f64;
                EnvImage::from_fn("sky", width, move |d| super::sky::sky(d, sun, t))
            }
        }
    }
}

/// The generated studio: a dark grey room, a large soft box above the front (radiance 8), two
/// smaller ones at the sides (3), a faint floor bounce.
fn studio(d: DVec3) -> DVec3 {
    let panel = |centre: DVec3, half_angle: f64, radiance: f64| {
        let c = d.dot(centre.normalize());
        // Soft edges: full inside half_angle, fading over 5°.
        let a = c.clamp(-1.0, 1.0).acos().to_degrees();
        radiance * ((half_angle + 5.0 - a) / 5.0).clamp(0.0, 1.0)
    };
    let room = if d.y > 0.0 { 0.05 } else { 0.08 };
    let lights = panel(DVec3::new(0.0, 1.0, 0.6), 25.0, 8.0)
        + panel(DVec3::new(1.0, 0.3, 0.0), 12.0, 3.0)
        + panel(DVec3::new(-1.0, 0.3, 0.2), 12.0, 3.0);
    DVec3::splat(room + lights)
}

/// The room: the radiance seen from its centre along `d`, traced to the box
/// x, z ∈ ±6, y ∈ −2..8 (the floor 2 below the eye). Grey walls (0.3–0.45, brighter towards
/// the lit ceiling) and six emitting panels: a large one overhead (radiance 9), a key panel on
/// the wall behind the usual camera (+Z, 7), a fill on −X (3.5), a rim strip on the back wall
/// (−Z, 6), a small one high on +X (5) and a low warm-neutral bounce strip on −X (1.5).
fn room(d: DVec3) -> DVec3 {
    const LO: DVec3 = DVec3::new(-6.0, -2.0, -6.0);
    const HI: DVec3 = DVec3::new(6.0, 8.0, 6.0);
    // The nearest wall along d: the smallest positive exit distance over the three axes.
    let t = (0..3)
        .filter(|&k| d[k].abs() > 1e-12)
        .map(|k| {
            if d[k] > 0.0 {
                HI[k] / d[k]
            } else {
                LO[k] / d[k]
            }
        })
        .fold(f64::INFINITY, f64::min);
    let p = d * t;
    // (axis, wall at, panel: [(a0, a1), (b0, b1)] in the other two axes in order, radiance)
    type Panel = (usize, f64, [(f64, f64); 2], f64);
    let panels: [Panel; 6] = [
        (1, HI.y, [(-2.5, 2.5), (-2.0, 2.0)], 9.0),
        (2, HI.z, [(-3.0, 3.0), (1.0, 5.0)], 7.0),
        (0, LO.x, [(0.5, 5.0), (-2.5, 2.5)], 3.5),
        (2, LO.z, [(-4.0, 4.0), (4.5, 6.0)], 6.0),
        (0, HI.x, [(4.0, 6.5), (-1.5, 1.5)], 5.0),
        (0, LO.x, [(-1.8, -0.8), (-5.0, 5.0)], 1.5),
    ];
    for (axis, at, [(a0, a1), (b0, b1)], radiance) in panels {
        let (a, b) = match axis {
            0 => (p.y, p.z),
            1 => (p.x, p.z),
            _ => (p.x, p.y),
        };
        if (p[axis] - at).abs() < 1e-6 && (a0..=a1).contains(&a) && (b0..=b1).contains(&b) {
            return DVec3::splat(radiance);
        }
    }
    // Walls: lit from above, brighter near the ceiling, the floor darkest.
    let grey = if (p.y - LO.y).abs() < 1e-6 {
        0.3
    } else {
        0.32 + 0.13 * ((p.y - LO.y) / (HI.y - LO.y))
    };
    DVec3::splat(grey)
}

/// What the GPU's precomputation starts from, made on the CPU.
#[derive(Clone, Debug)]
pub struct EnvInputs {
    /// The map's sun, taken out of the maps below and lit apart (see [`extract_sun`]).
    pub sun: Option<Sun>,
    /// The map at a power-of-two width ([`MIN_SOURCE_WIDTH`]..=[`MAX_SOURCE_WIDTH`]), then its
    /// box-filtered mip levels (each texel weighted by its solid angle) down to 2 x 1: level 0
    /// is the background and the mirror, the chain the prefilter's source.
    pub chain: Vec<EnvImage>,
    /// Irradiance E(n), [`IRRADIANCE_WIDTH`] wide: the map convolved with the cosine lobe.
    pub irradiance: EnvImage,
    /// The power of two the GPU's half-float copies are divided by ([`HALF_FLOAT_CEILING`]).
    pub scale: f32,
}

/// Rec. 709 luminance of a texel.
fn luminance(t: &[f32; 3]) -> f64 {
    0.2126 * t[0] as f64 + 0.7152 * t[1] as f64 + 0.0722 * t[2] as f64
}

/// A texel as a vector.
fn rgb(t: [f32; 3]) -> DVec3 {
    DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64)
}

/// The direction of the centre of texel (x, y) of a map `width` x `height`.
pub fn texel_direction(x: usize, y: usize, width: usize, height: usize) -> DVec3 {
    uv_to_direction(
        (x as f64 + 0.5) / width as f64,
        (y as f64 + 0.5) / height as f64,
    )
}

/// `row(y)` for every y in 0..height, on every core.
pub fn parallel_rows<T: Send>(height: usize, row: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(height.max(1));
    let chunk = height.div_ceil(threads.max(1));
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let row = &row;
                scope.spawn(move || {
                    (t * chunk..((t + 1) * chunk).min(height))
                        .map(row)
                        .collect::<Vec<T>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a precomputation thread panicked"))
            .collect()
    })
}
impl Environment {
    /// The inputs of the precomputation (generated sources at 1024 x 512).
    pub fn inputs(&self) -> EnvInputs {
        Self::inputs_of(&self.source_image())
    }

    /// The map the inputs are made from: the loaded one, or the generated one.
    pub fn source_image(&self) -> EnvImage {
        self.source.image(self.source.width())
    }

    /// The inputs made from `image`, a [`Environment::source_image`].
    pub fn inputs_of(image: &EnvImage) -> EnvInputs {
        let (level0, sun) = extract_sun(&source_level(image));
        let chain = mip_chain(level0);
        let irradiance = irradiance_map(&chain[0]);
        let ceiling = chain[0].max_radiance().max(irradiance.max_radiance() / PI);
        let scale = if ceiling > HALF_FLOAT_CEILING {
            (ceiling / HALF_FLOAT_CEILING).log2().ceil().exp2() as f32
        } else {
            1.0
        };
        EnvInputs {
            sun,
            chain,
            irradiance,
            scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orientation_is_the_documented_one() {
        // The centre column is −Z, u grows towards +X, the top row is +Y.
        let (u, v) = direction_to_uv(DVec3::NEG_Z);
        assert!((u - 0.5).abs() < 1e-12 && (v - 0.5).abs() < 1e-12);
        let (u, _) = direction_to_uv(DVec3::X);
        assert!((u - 0.75).abs() < 1e-12, "{u}");
        let (_, v) = direction_to_uv(DVec3::Y);
        assert!(v.abs() < 1e-12);
        for d in [DVec3::new(0.3, 0.5, -0.8), DVec3::new(-0.9, -0.1, 0.4)] {
            let d = d.normalize();
            let (u, v) = direction_to_uv(d);
            assert!((uv_to_direction(u, v) - d).length() < 1e-9);
        }
        // Rotating the environment by 90° (counter-clockwise from above, +X towards −Z) shows
        // at −Z what was at +X.
        let seen = into_environment(DVec3::NEG_Z, 90.0);
        assert!((seen - DVec3::X).length() < 1e-9, "{seen}");
    }

    /// A map whose brightest texel is far past half floats' 65504 gets a scale that brings it
    /// under the ceiling, and its power is kept down the chain.
    #[test]
    fn a_sun_past_half_floats_is_scaled_not_clamped_and_keeps_its_power() {
        let sun = DVec3::new(0.2, 0.7, -0.3).normalize();
        let img = EnvImage::from_fn("sun", 512, |d| {
            DVec3::splat(if d.dot(sun) > 0.9995 { 5e5 } else { 1.0 })
        });
        let env = Environment::new(EnvSource::Map(img));
        let inputs = env.inputs();
        assert!(inputs.scale >= 32.0, "{}", inputs.scale);
        assert!(inputs.chain[0].max_radiance() / inputs.scale as f64 <= HALF_FLOAT_CEILING);
        let power = |l: &EnvImage| {
            (0..l.height as usize)
                .map(|y| {
                    (0..l.width as usize)
                        .map(|x| l.texels[y * l.width as usize + x][0] as f64)
                        .sum::<f64>()
                        * texel_solid_angle(y, l.width as usize, l.height as usize)
                })
                .sum::<f64>()
        };
        let p0 = power(&inputs.chain[0]);
        for level in &inputs.chain[1..6] {
            assert!(
                (power(level) - p0).abs() < 0.01 * p0,
                "{} vs {p0}",
                power(level)
            );
        }
    }
}
