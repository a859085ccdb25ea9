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

/// The largest map side accepted, in pixels.
pub const MAX_ENVIRONMENT_SIDE: u32 = 8192;
/// The largest radiance a map's texel may hold (times its intensity): ten thousand times the
/// brightest sun of a real HDRI, and far from where the shading's products overflow `f32`.
pub const MAX_RADIANCE: f64 = 1e12;
/// The largest `intensity` an environment takes (times [`MAX_RADIANCE`], still far from where
/// `f32` overflows).
pub const MAX_INTENSITY: f64 = 1e4;
/// The map as used is a power of two wide, at most this (an 8k map is box-filtered to it):
/// the background, the mirror and the prefilter's source.
pub const MAX_SOURCE_WIDTH: u32 = 4096;
/// ... and at least this (a smaller map is resampled up to it, bilinearly).
pub const MIN_SOURCE_WIDTH: u32 = 64;
/// The prefiltered chain's levels halve in width and double in α = roughness²; level `w`
/// wide is filtered at α = `LOBE_TEXELS / w`, so each level's lobe spans the same number of
/// its texels and the last, [`LOBE_TEXELS`] wide, is α = 1.
pub const LOBE_TEXELS: u32 = 16;
/// The widest prefiltered level: half the source, at most this.
pub const MAX_FIRST_LEVEL_WIDTH: u32 = 1024;
/// Filtered-importance samples per prefiltered texel (Křivánek & Colbert 2008: each reads the
/// source's mip level whose texels are the sample's share of the lobe), by the level's width:
/// 2¹⁶ / width, 64 to 1024 — the narrow levels have the most texels and the smallest lobes.
/// Against 4096 unfiltered samples on the studio, 256 leave a mean error of 1.6–3.3%, 1024 of
/// 0.5–0.8% (`the_prefilters_choices_measured` in tests/environment.rs prints these).
pub fn prefilter_samples(width: u32) -> u32 {
    (65536 / width.max(1)).clamp(64, 1024)
}
/// The lod bias of the filtered importance sampling: 0. Křivánek & Colbert's +1 (footprints
/// four times the sample's share) blurs the lobe: at 64 samples it triples the error (4.6 →
/// 15% at α = 1/16, 11 → 39% at α = 1); with the sun taken out ([`extract_sun`]) nothing is
/// left bright enough to need it.
pub const PREFILTER_LOD_BIAS: f64 = 0.0;
/// Width of the irradiance map (height half of it).
pub const IRRADIANCE_WIDTH: u32 = 64;
/// Width of the copy the irradiance's convolution sums over (the brightest texels of the full
/// map are summed apart, at their own direction: [`HOT_TEXELS`]).
pub const IRRADIANCE_SOURCE_WIDTH: u32 = 128;
/// How many of the map's most powerful texels the irradiance sums at full resolution.
pub const HOT_TEXELS: usize = 1024;
/// The GPU keeps the maps as half floats (largest 65504) divided by a power of two that brings
/// the brightest texel under this: a sun of 10⁶ keeps all its energy and its 11-bit precision.
pub const HALF_FLOAT_CEILING: f64 = 16384.0;
/// Side of the split-sum table (n·v across, roughness down).
pub const LUT_SIDE: usize = 32;
/// Samples per split-sum table entry.
pub const LUT_SAMPLES: u32 = 1024;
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
            let t = self.texels[yi * self.width as usize + xi];
            DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64)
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
                let d = uv_to_direction(
                    (x as f64 + 0.5) / width as f64,
                    (y as f64 + 0.5) / height as f64,
                );
                let r = radiance(d);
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
    /// The equirectangular map of this source (generated ones at `width`).
    pub fn image(&self, width: u32) -> EnvImage {
        match self {
            EnvSource::Map(img) => img.clone(),
            EnvSource::Uniform(c) => {
                let c = Vec3::from_array(*c).as_dvec3();
                EnvImage::from_fn("uniform", width, |_| c)
            }
            EnvSource::Studio => EnvImage::from_fn("studio", width, studio),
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

/// A map's sun, taken out of it and lit as a light of its own: a small source that holds much
/// of the map's power is what the split sum (a lobe around the mirror direction) and a
/// sampled prefilter get most wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit direction towards it, in the environment's frame.
    pub direction: DVec3,
    /// Its irradiance on a surface facing it (RGB): its radiance above the sky around it,
    /// integrated over its texels.
    pub irradiance: DVec3,
    /// The angular radius (radians) of a disc of its texels' solid angle.
    pub radius: f64,
}

/// A texel is the sun's when it is within this of the brightest texel...
pub const SUN_SEARCH_DEG: f64 = 4.0;
/// ... at least this share of its luminance...
pub const SUN_THRESHOLD: f64 = 0.01;
/// ... and the brightest texel is at least this many times the map's mean luminance.
pub const SUN_CONTRAST: f64 = 200.0;

fn luminance(t: &[f32; 3]) -> f64 {
    0.2126 * t[0] as f64 + 0.7152 * t[1] as f64 + 0.0722 * t[2] as f64
}

/// Finds `level0`'s sun, if it has one, and replaces its texels by the sky just around it
/// (the mean of the texels 1.5–2.5 times as far out as the sun's extent): the residual map
/// and the sun together hold the map's power.
pub fn extract_sun(level0: &EnvImage) -> (EnvImage, Option<Sun>) {
    let (w, h) = (level0.width as usize, level0.height as usize);
    let texel_dir = |i: usize| {
        uv_to_direction(
            ((i % w) as f64 + 0.5) / w as f64,
            ((i / w) as f64 + 0.5) / h as f64,
        )
    };
    let (mut peak, mut peak_i, mut total, mut area) = (0f64, 0usize, 0f64, 0f64);
    for (i, t) in level0.texels.iter().enumerate() {
        let (l, omega) = (luminance(t), texel_solid_angle(i / w, w, h));
        total += l * omega;
        area += omega;
        if l > peak {
            (peak, peak_i) = (l, i);
        }
    }
    let mean = total / area;
    if peak <= 0.0 || peak < SUN_CONTRAST * mean {
        return (level0.clone(), None);
    }
    let centre = texel_dir(peak_i);
    let cos_search = SUN_SEARCH_DEG.to_radians().cos();
    // The rows the search cone can reach.
    let theta = centre.y.clamp(-1.0, 1.0).acos();
    let reach = SUN_SEARCH_DEG.to_radians() * 2.6;
    let row = |t: f64| ((t / PI * h as f64).floor().clamp(0.0, h as f64 - 1.0)) as usize;
    let rows = row(theta - reach)..=row(theta + reach);
    let mut members = Vec::new();
    let mut extent = 0f64;
    for y in rows.clone() {
        for x in 0..w {
            let i = y * w + x;
            let d = texel_dir(i);
            if d.dot(centre) >= cos_search && luminance(&level0.texels[i]) >= SUN_THRESHOLD * peak {
                extent = extent.max(d.dot(centre).clamp(-1.0, 1.0).acos());
                members.push(i);
            }
        }
    }
    // Bright out to the search's edge: a large source (a window, a soft box), not a sun; the
    // maps keep it.
    if extent > 0.75 * SUN_SEARCH_DEG.to_radians() {
        return (level0.clone(), None);
    }
    let texel_angle = PI / h as f64;
    let (inner, outer) = (
        (1.5 * extent + texel_angle).cos(),
        (2.5 * extent + 2.0 * texel_angle).cos(),
    );
    let (mut fill, mut fill_w) = (DVec3::ZERO, 0.0);
    for y in rows {
        for x in 0..w {
            let i = y * w + x;
            let c = texel_dir(i).dot(centre);
            if c < inner && c >= outer {
                let t = level0.texels[i];
                let omega = texel_solid_angle(y, w, h);
                fill += DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64) * omega;
                fill_w += omega;
            }
        }
    }
    let fill = if fill_w > 0.0 {
        fill / fill_w
    } else {
        DVec3::ZERO
    };
    let mut residual = level0.clone();
    let (mut irradiance, mut direction, mut omega_sum) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    for &i in &members {
        let t = level0.texels[i];
        let omega = texel_solid_angle(i / w, w, h);
        let above = (DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64) - fill).max(DVec3::ZERO);
        irradiance += above * omega;
        direction += texel_dir(i) * (above.x + above.y + above.z) * omega;
        omega_sum += omega;
        let kept = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64).min(fill);
        residual.texels[i] = kept.as_vec3().to_array();
    }
    let sun = Sun {
        direction: direction.try_normalize().unwrap_or(centre),
        irradiance,
        radius: (omega_sum / PI).sqrt(),
    };
    (residual, Some(sun))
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

/// Everything the environment pass reads, precomputed on the CPU.
#[derive(Clone, Debug)]
pub struct EnvMaps {
    /// The inputs: the map's chain, the irradiance, the scale.
    pub inputs: EnvInputs,
    /// The prefiltered radiance, level `j` [`first_level_width`] / 2^j wide, filtered at
    /// α = [`LOBE_TEXELS`] / its width.
    pub prefiltered: Vec<EnvImage>,
    /// The split sum's (scale, bias) of F0, n·v across, roughness down, `LUT_SIDE`².
    pub lut: Vec<[f32; 2]>,
}

/// The width of the first prefiltered level for a source `source_width` wide.
pub fn first_level_width(source_width: u32) -> u32 {
    (source_width / 2).min(MAX_FIRST_LEVEL_WIDTH)
}

/// The widths of the prefiltered levels: from [`first_level_width`] halving to [`LOBE_TEXELS`].
pub fn level_widths(source_width: u32) -> Vec<u32> {
    let mut w = first_level_width(source_width);
    let mut out = Vec::new();
    while w >= LOBE_TEXELS {
        out.push(w);
        w /= 2;
    }
    out
}

/// The α (roughness²) a level `width` wide is filtered at.
pub fn level_alpha(width: u32) -> f64 {
    LOBE_TEXELS as f64 / width as f64
}

/// The solid angle of a texel of row `y` of a map `width` x `height`.
fn texel_solid_angle(y: usize, width: usize, height: usize) -> f64 {
    let theta = (y as f64 + 0.5) / height as f64 * PI;
    (2.0 * PI / width as f64) * (PI / height as f64) * theta.sin()
}

impl EnvImage {
    /// The next mip level: each texel the solid-angle-weighted mean of the 2 x 2 it covers
    /// (the two rows weigh as the sines of their polar angles), so the map's power is kept.
    pub fn half(&self) -> EnvImage {
        let (w, h) = (self.width as usize, self.height as usize);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut texels = Vec::with_capacity(nw * nh);
        for y in 0..nh {
            let rows = [(2 * y).min(h - 1), (2 * y + 1).min(h - 1)];
            let weights = rows.map(|r| texel_solid_angle(r, w, h));
            let total = 2.0 * (weights[0] + weights[1]);
            for x in 0..nw {
                let mut sum = [0f64; 3];
                for (r, wr) in rows.iter().zip(weights) {
                    for c in [(2 * x).min(w - 1), (2 * x + 1).min(w - 1)] {
                        let t = self.texels[r * w + c];
                        for k in 0..3 {
                            sum[k] += t[k] as f64 * wr;
                        }
                    }
                }
                texels.push(sum.map(|v| (v / total) as f32));
            }
        }
        EnvImage {
            name: self.name.clone(),
            width: nw as u32,
            height: nh as u32,
            texels,
        }
    }

    /// The largest component of any texel.
    pub fn max_radiance(&self) -> f64 {
        self.texels
            .iter()
            .flat_map(|t| t.iter())
            .fold(0f32, |m, &c| m.max(c)) as f64
    }
}

/// The map at the width the chain starts from: a power of two within
/// [`MIN_SOURCE_WIDTH`]..=[`MAX_SOURCE_WIDTH`] (box-filtered down, or bilinear up).
pub fn source_level(img: &EnvImage) -> EnvImage {
    let pow2 = if img.width.is_power_of_two() {
        img.width
    } else {
        img.width.next_power_of_two() / 2
    };
    let width = pow2.clamp(MIN_SOURCE_WIDTH, MAX_SOURCE_WIDTH);
    if width == img.width {
        img.clone()
    } else if width < img.width {
        img.downsampled(width)
    } else {
        let mut up = EnvImage::from_fn("", width, |d| img.sample(d));
        up.name = img.name.clone();
        up
    }
}

/// The mip chain of `level0` down to 2 x 1.
pub fn mip_chain(level0: EnvImage) -> Vec<EnvImage> {
    let mut chain = vec![level0];
    while chain.last().unwrap().height > 1 {
        let next = chain.last().unwrap().half();
        chain.push(next);
    }
    chain
}

/// GL's trilinear `textureLod(chain, uv(d), lod)`: bilinear in the two levels around `lod`
/// (clamped to the chain), mixed by its fraction.
pub fn sample_chain(chain: &[EnvImage], d: DVec3, lod: f64) -> DVec3 {
    let lod = lod.clamp(0.0, (chain.len() - 1) as f64);
    let l0 = lod.floor() as usize;
    let f = lod - l0 as f64;
    let a = chain[l0].sample(d);
    if f == 0.0 {
        return a;
    }
    a * (1.0 - f) + chain[(l0 + 1).min(chain.len() - 1)].sample(d) * f
}

/// The irradiance E(n) = ∫ L(l) max(0, n·l) dl of `level0` at each texel of a map
/// [`IRRADIANCE_WIDTH`] wide: the [`HOT_TEXELS`] most powerful texels summed each at its own
/// direction, the rest through a [`IRRADIANCE_SOURCE_WIDTH`]-wide copy (its texels' power at
/// their centres). Exact to the quadrature: no ringing, never negative.
pub fn irradiance_map(level0: &EnvImage) -> EnvImage {
    let (w, h) = (level0.width as usize, level0.height as usize);
    let lum = |t: &[f32; 3]| 0.2126 * t[0] as f64 + 0.7152 * t[1] as f64 + 0.0722 * t[2] as f64;
    // The hot texels: the largest powers (radiance times solid angle).
    let mut powers: Vec<(f64, usize)> = (0..w * h)
        .map(|i| (lum(&level0.texels[i]) * texel_solid_angle(i / w, w, h), i))
        .collect();
    let k = HOT_TEXELS.min(powers.len());
    if k < powers.len() {
        powers.select_nth_unstable_by(k, |a, b| b.0.total_cmp(&a.0));
    }
    let mut hot = vec![false; w * h];
    let mut points: Vec<(DVec3, DVec3)> = Vec::new();
    for &(_, i) in &powers[..k] {
        hot[i] = true;
    }
    // The rest, summed into a coarse copy as power.
    let cw = (IRRADIANCE_SOURCE_WIDTH as usize).min(w);
    let ch = cw / 2;
    let mut coarse = vec![DVec3::ZERO; cw * ch];
    for y in 0..h {
        let omega = texel_solid_angle(y, w, h);
        for x in 0..w {
            let t = level0.texels[y * w + x];
            let p = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64) * omega;
            if hot[y * w + x] {
                let d = uv_to_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
                points.push((d, p));
            } else {
                coarse[(y * ch / h) * cw + x * cw / w] += p;
            }
        }
    }
    for y in 0..ch {
        for x in 0..cw {
            let p = coarse[y * cw + x];
            if p != DVec3::ZERO {
                let d = uv_to_direction((x as f64 + 0.5) / cw as f64, (y as f64 + 0.5) / ch as f64);
                points.push((d, p));
            }
        }
    }
    let width = IRRADIANCE_WIDTH;
    let height = (width / 2) as usize;
    let rows: Vec<Vec<[f32; 3]>> = parallel_rows(height, |y| {
        (0..width as usize)
            .map(|x| {
                let n = uv_to_direction(
                    (x as f64 + 0.5) / width as f64,
                    (y as f64 + 0.5) / height as f64,
                );
                let e = points
                    .iter()
                    .fold(DVec3::ZERO, |acc, (d, p)| acc + *p * n.dot(*d).max(0.0));
                e.as_vec3().to_array()
            })
            .collect()
    });
    EnvImage {
        name: level0.name.clone(),
        width,
        height: height as u32,
        texels: rows.into_iter().flatten().collect(),
    }
}

/// `row(y)` for every y in 0..height, on every core.
fn parallel_rows<T: Send>(height: usize, row: impl Fn(usize) -> T + Sync) -> Vec<T> {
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
            .flat_map(|h| h.join().expect("an irradiance thread panicked"))
            .collect()
    })
}

/// The i-th point of a 2D Hammersley set of `n`.
fn hammersley(i: u32, n: u32) -> (f64, f64) {
    (
        i as f64 / n as f64,
        (i.reverse_bits() as f64) / 4294967296.0,
    )
}

/// A GGX half vector around +Z for α from the unit square point (a, b).
fn ggx_half(a: f64, b: f64, alpha: f64) -> DVec3 {
    let phi = 2.0 * PI * a;
    let cos_t = ((1.0 - b) / (1.0 + (alpha * alpha - 1.0) * b)).sqrt();
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// Two unit vectors completing unit `n` to an orthonormal frame (Duff et al. 2017, as
/// `frame` in environment.frag).
pub fn frame(n: DVec3) -> (DVec3, DVec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let c = n.x * n.y * a;
    (
        DVec3::new(1.0 + s * n.x * n.x * a, s * c, -s * n.x),
        DVec3::new(c, s + n.y * n.y * a, -n.y),
    )
}

/// The prefiltered radiance around unit direction `n` at `alpha` (roughness²), as stage 1 of
/// environment.frag computes it: `samples` GGX-distributed half vectors (a Hammersley set)
/// around n = v = r (Karis's assumption), each direction l weighted by G1(n·l) and read from
/// the chain's level whose texels cover the sample's share of the lobe — filtered importance
/// sampling (Křivánek & Colbert 2008): lod = ½ log2(Ωs / Ωp) + bias, Ωs = 1 / (N pdf(l)) the
/// sample's solid angle, pdf(l) = D(h) / 4 with n = v, Ωp a level-0 texel's at l.
pub fn prefilter_at(chain: &[EnvImage], n: DVec3, alpha: f64, samples: u32, bias: f64) -> DVec3 {
    let r = alpha.sqrt().clamp(crate::brdf::MIN_ROUGHNESS, 1.0);
    let alpha = r * r;
    let (w0, h0) = (chain[0].width as f64, chain[0].height as f64);
    let (t, b) = frame(n);
    let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
    for i in 0..samples {
        let (a, c) = hammersley(i, samples);
        let h = ggx_half(a, c, alpha);
        let noh = h.z;
        let h = t * h.x + b * h.y + n * h.z;
        let l = 2.0 * n.dot(h) * h - n;
        let nol = n.dot(l);
        if nol > 0.0 {
            let pdf = crate::brdf::d_ggx(noh, r) / 4.0;
            let omega_s = 1.0 / (samples as f64 * pdf);
            let sin_theta = (1.0 - l.y * l.y).max(0.0).sqrt().max(1.0 / h0);
            let omega_p = (2.0 * PI / w0) * (PI / h0) * sin_theta;
            let lod = (0.5 * (omega_s / omega_p).log2() + bias).max(0.0);
            // With n = v, D G F / (4 n·v n·l) n·l over l's density D / 4 is G(n·l) F: each
            // sample weighs the paper's shadowing G1(n·l) (F left to the table).
            let w = crate::brdf::g_schlick_ggx(nol, r);
            sum += sample_chain(chain, l.normalize(), lod) * w;
            weight += w;
        }
    }
    if weight > 0.0 {
        sum / weight
    } else {
        chain[0].sample(n)
    }
}

/// One prefiltered level `width` wide ([`prefilter_at`] at each texel's centre, α =
/// [`level_alpha`]).
pub fn prefilter(chain: &[EnvImage], width: u32, samples: u32) -> EnvImage {
    let alpha = level_alpha(width);
    let height = (width / 2) as usize;
    let rows = parallel_rows(height, |y| {
        (0..width as usize)
            .map(|x| {
                let n = uv_to_direction(
                    (x as f64 + 0.5) / width as f64,
                    (y as f64 + 0.5) / height as f64,
                );
                prefilter_at(chain, n, alpha, samples, PREFILTER_LOD_BIAS)
                    .as_vec3()
                    .to_array()
            })
            .collect::<Vec<_>>()
    });
    EnvImage {
        name: PathBuf::from("prefiltered"),
        width,
        height: height as u32,
        texels: rows.into_iter().flatten().collect(),
    }
}

impl EnvMaps {
    /// The specular light's radiance towards `d` (the environment's frame) at `roughness`, as
    /// `prefiltered` in environment.frag reads it: below the first level's α, the map itself
    /// mixed with that level by α / α₀; above, the chain at lod log2(α / α₀), trilinear.
    pub fn prefiltered_at(&self, d: DVec3, roughness: f64) -> DVec3 {
        let alpha = roughness.clamp(crate::brdf::MIN_ROUGHNESS, 1.0).powi(2);
        let alpha0 = level_alpha(self.prefiltered[0].width);
        let lod = (alpha / alpha0).log2();
        let blurred = sample_chain(&self.prefiltered, d, lod);
        if lod < 0.0 {
            let t = alpha / alpha0;
            self.inputs.chain[0].sample(d) * (1.0 - t) + blurred * t
        } else {
            blurred
        }
    }
}

/// The split sum's (A, B) for n·v and roughness with the paper's own specular BRDF (GGX D,
/// Smith-Schlick G with the direct-light k = (r + 1)² / 8, Schlick F): ∫ f·cos = F0·A + B.
/// The paper's k (not Karis's α/2 for image lighting) so that a uniform environment gives
/// exactly the directional albedo of the BRDF the lights use.
pub fn split_sum(nov: f64, roughness: f64, samples: u32) -> (f64, f64) {
    let r = roughness.clamp(crate::brdf::MIN_ROUGHNESS, 1.0);
    let nov = nov.max(1e-4);
    let v = DVec3::new((1.0 - nov * nov).max(0.0).sqrt(), 0.0, nov);
    let (mut a_sum, mut b_sum) = (0.0, 0.0);
    for i in 0..samples {
        let (a, b) = hammersley(i, samples);
        let h = ggx_half(a, b, r * r);
        let l = 2.0 * v.dot(h) * h - v;
        let (nol, noh, voh) = (l.z, h.z.max(0.0), v.dot(h).max(0.0));
        if nol <= 0.0 {
            continue;
        }
        // With H drawn from D·(n·h), the estimator of ∫ D G F / (4 n·v n·l) · n·l dω is
        // G · v·h / (n·h · n·v) · F (the 0.001 of the denominator is left out: < 0.1%).
        let g = crate::brdf::g_smith(nov, nol, r);
        let g_vis = g * voh / (noh * nov).max(1e-12);
        let fc = (1.0 - voh).powi(5);
        a_sum += (1.0 - fc) * g_vis;
        b_sum += fc * g_vis;
    }
    (a_sum / samples as f64, b_sum / samples as f64)
}

impl Environment {
    /// The inputs of the precomputation (generated sources at 1024 x 512).
    pub fn inputs(&self) -> EnvInputs {
        let (level0, sun) = extract_sun(&source_level(&self.source.image(1024)));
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

    /// Precomputes what the environment pass reads, all on the CPU: the reference the GPU's
    /// precomputation (`render::environment`, the same sampling) is tested against.
    pub fn precompute(&self) -> EnvMaps {
        let inputs = self.inputs();
        let prefiltered = level_widths(inputs.chain[0].width)
            .into_iter()
            .map(|w| prefilter(&inputs.chain, w, prefilter_samples(w)))
            .collect();
        EnvMaps {
            inputs,
            prefiltered,
            lut: split_sum_table(LUT_SAMPLES),
        }
    }
}

/// The split-sum table, `LUT_SIDE`² entries, n·v across, roughness down, both from 0 to 1
/// inclusive (entry i at i / (LUT_SIDE − 1): the shader reads texel centres, so roughness 1 and
/// n·v 1 are entries, not clamped to the nearest centre).
pub fn split_sum_table(samples: u32) -> Vec<[f32; 2]> {
    let mut lut = Vec::with_capacity(LUT_SIDE * LUT_SIDE);
    let last = (LUT_SIDE - 1) as f64;
    for j in 0..LUT_SIDE {
        for i in 0..LUT_SIDE {
            let nov = i as f64 / last;
            let r = j as f64 / last;
            let (a, b) = split_sum(nov, r, samples);
            lut.push([a as f32, b as f32]);
        }
    }
    lut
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

    #[test]
    fn a_uniform_environment_has_irradiance_pi_and_a_flat_prefilter() {
        let env = Environment::new(EnvSource::Uniform([1.0; 3]));
        let maps = env.precompute();
        for n in [DVec3::Y, DVec3::X, DVec3::new(0.3, -0.7, 0.2).normalize()] {
            let e = maps.inputs.irradiance.sample(n);
            assert!((e.x - PI).abs() < 0.01 * PI, "{e}");
        }
        for level in maps.prefiltered.iter().chain(&maps.inputs.chain) {
            assert!(level.texels.iter().all(|t| (t[0] - 1.0).abs() < 1e-4));
        }
        assert_eq!(maps.inputs.scale, 1.0);
    }

    #[test]
    fn the_chain_and_the_levels_have_the_documented_sizes() {
        let odd = EnvImage::from_fn("odd", 300, |_| DVec3::ONE);
        assert_eq!(source_level(&odd).width, 256);
        let tiny = EnvImage::from_fn("tiny", 8, |_| DVec3::ONE);
        assert_eq!(source_level(&tiny).width, MIN_SOURCE_WIDTH);
        let chain = mip_chain(source_level(&odd));
        assert_eq!(chain.last().map(|l| (l.width, l.height)), Some((2, 1)));
        assert_eq!(level_widths(1024), vec![512, 256, 128, 64, 32, 16]);
        assert_eq!(level_widths(4096)[0], 1024);
        assert_eq!(level_alpha(16), 1.0);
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

    /// The split sum against the brute-force directional albedo of the paper's specular lobe
    /// (`brdf::directional_albedo`, a metal of albedo 1: its specular part alone).
    #[test]
    fn the_split_sum_is_the_papers_specular_albedo() {
        for r in [0.2, 0.5, 1.0] {
            for nov in [0.2, 0.6, 0.95] {
                let (a, b) = split_sum(nov, r, 4096);
                let v = DVec3::new((1.0 - nov * nov).sqrt(), 0.0, nov);
                let cpu = crate::brdf::directional_albedo(v, DVec3::ONE, 1.0, r, 96).x;
                assert!(
                    ((a + b) - cpu).abs() < 0.02 * cpu.max(0.1),
                    "r {r} n·v {nov}: {} vs {cpu}",
                    a + b
                );
            }
        }
    }
}
