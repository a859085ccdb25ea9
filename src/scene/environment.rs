//! Light from an environment (beyond the paper): an equirectangular radiance map — loaded
//! (Radiance `.hdr`, OpenEXR) or generated (a studio of soft boxes, Preetham's sky, a uniform
//! colour) — and what the environment pass needs of it, precomputed here on the CPU: its
//! irradiance as 9 spherical-harmonic coefficients (Ramamoorthi & Hanrahan 2001), its
//! radiance prefiltered by the paper's GGX lobe at six roughnesses, and the split-sum table
//! (Karis 2013) of the paper's specular BRDF.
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
/// Roughness levels of the prefiltered radiance: level i is roughness i / (LEVELS − 1).
pub const LEVELS: usize = 6;
/// Side of the split-sum table (n·v across, roughness down).
pub const LUT_SIDE: usize = 32;
/// Width of the prefiltered levels (height half of it).
pub const PREFILTER_WIDTH: u32 = 128;
/// Width of the map the prefilter samples (a box-filtered copy: wider maps alias).
pub const PREFILTER_SOURCE_WIDTH: u32 = 256;
/// GGX samples per prefiltered texel of the levels above 0: against 8192 samples on the studio,
/// 96 leave a mean error of 5–9%, 512 of 1.0–2.2%, 1024 of 0.4–1.3% at twice the time
/// (`the_prefilters_choices_measured` in tests/environment.rs prints these).
pub const PREFILTER_SAMPLES: u32 = 512;

/// The samples of prefiltered level `level`: none for level 0 (roughness 0, the mirror: the
/// map itself, sampled at the level's texels).
pub fn prefilter_samples(level: usize) -> u32 {
    if level == 0 {
        0
    } else {
        PREFILTER_SAMPLES
    }
}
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
        if texels
            .iter()
            .any(|t| t.iter().any(|c| !c.is_finite() || *c < 0.0))
        {
            return Err(bad("holds a negative or non-finite radiance".into()));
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

/// Everything the environment pass reads, precomputed on the CPU.
#[derive(Clone, Debug)]
pub struct EnvMaps {
    /// The map for the background (at most 2048 wide).
    pub background: EnvImage,
    /// Irradiance, 9 SH coefficients (bands 0–2), already convolved with the cosine.
    pub irradiance_sh: [[f32; 3]; 9],
    /// Radiance prefiltered by the GGX lobe, level i at roughness i / (LEVELS − 1), all
    /// 128 x 64.
    pub prefiltered: Vec<EnvImage>,
    /// The split sum's (scale, bias) of F0, n·v across, roughness down, `LUT_SIDE`².
    pub lut: Vec<[f32; 2]>,
}

/// The 9 real SH basis functions at unit `d`.
fn sh_basis(d: DVec3) -> [f64; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282095,
        0.488603 * y,
        0.488603 * z,
        0.488603 * x,
        1.092548 * x * y,
        1.092548 * y * z,
        0.315392 * (3.0 * z * z - 1.0),
        1.092548 * x * z,
        0.546274 * (x * x - y * y),
    ]
}

/// Irradiance E(n) from convolved SH coefficients (the CPU side of the shader's).
pub fn irradiance(sh: &[[f32; 3]; 9], n: DVec3) -> DVec3 {
    let b = sh_basis(n);
    (0..9).fold(DVec3::ZERO, |acc, i| {
        acc + DVec3::new(sh[i][0] as f64, sh[i][1] as f64, sh[i][2] as f64) * b[i]
    })
}

fn project_sh(img: &EnvImage) -> [[f32; 3]; 9] {
    let mut c = [DVec3::ZERO; 9];
    let (w, h) = (img.width as usize, img.height as usize);
    for y in 0..h {
        let theta = (y as f64 + 0.5) / h as f64 * PI;
        let d_omega = (2.0 * PI / w as f64) * (PI / h as f64) * theta.sin();
        for x in 0..w {
            let d = uv_to_direction((x as f64 + 0.5) / w as f64, (y as f64 + 0.5) / h as f64);
            let t = img.texels[y * w + x];
            let l = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64);
            for (i, b) in sh_basis(d).iter().enumerate() {
                c[i] += l * *b * d_omega;
            }
        }
    }
    // Cosine-lobe convolution (Ramamoorthi & Hanrahan): Â0 = π, Â1 = 2π/3, Â2 = π/4.
    let a = [
        PI,
        2.0 * PI / 3.0,
        2.0 * PI / 3.0,
        2.0 * PI / 3.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
        PI / 4.0,
    ];
    std::array::from_fn(|i| (c[i] * a[i]).as_vec3().to_array())
}

/// The i-th point of a 2D Hammersley set of `n`.
fn hammersley(i: u32, n: u32) -> (f64, f64) {
    (
        i as f64 / n as f64,
        (i.reverse_bits() as f64) / 4294967296.0,
    )
}

/// A GGX half vector around +Z for roughness `r` (α = r²) from the unit square point (a, b).
fn ggx_half(a: f64, b: f64, r: f64) -> DVec3 {
    let alpha = r * r;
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

/// The prefiltered radiance around unit direction `n` at `roughness`, as stage 1 of
/// environment.frag computes it: `samples` GGX-distributed half vectors (a Hammersley set)
/// around n = v = r (Karis's assumption), each direction l weighted by G1(n·l). `samples` 0:
/// the map itself.
pub fn prefilter_at(src: &EnvImage, n: DVec3, roughness: f64, samples: u32) -> DVec3 {
    let r = roughness.clamp(crate::brdf::MIN_ROUGHNESS, 1.0);
    let (t, b) = frame(n);
    let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
    for i in 0..samples {
        let (a, c) = hammersley(i, samples);
        let h = ggx_half(a, c, r);
        let h = t * h.x + b * h.y + n * h.z;
        let l = 2.0 * n.dot(h) * h - n;
        let nol = n.dot(l);
        if nol > 0.0 {
            // With n = v, D G F / (4 n·v n·l) n·l over l's density D / 4 is G(n·l) F: each
            // sample weighs the paper's shadowing G1(n·l) (F left to the table). Karis weighs
            // by n·l instead; against a brute-force integral this takes a metal's error from
            // 13% to 10% at roughness 0.5 and from 5% to 0.3% at 1 (docs/frame.md).
            let w = crate::brdf::g_schlick_ggx(nol, r);
            sum += src.sample(l) * w;
            weight += w;
        }
    }
    if weight > 0.0 {
        sum / weight
    } else {
        src.sample(n)
    }
}

/// One prefiltered level, [`PREFILTER_WIDTH`] wide ([`prefilter_at`] at each texel's centre).
pub fn prefilter(src: &EnvImage, roughness: f64, samples: u32) -> EnvImage {
    EnvImage::from_fn("prefiltered", PREFILTER_WIDTH, |n| {
        prefilter_at(src, n, roughness, samples)
    })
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
        let h = ggx_half(a, b, r);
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

/// What the GPU precomputation starts from, made on the CPU: the background map, the small
/// copy the prefilter samples, and the SH irradiance (cheap at this size).
#[derive(Clone, Debug)]
pub struct EnvInputs {
    /// The map for the background (at most 2048 wide).
    pub background: EnvImage,
    /// [`PREFILTER_SOURCE_WIDTH`] wide, box-filtered: what the prefilter samples.
    pub small: EnvImage,
    /// Irradiance, 9 SH coefficients (bands 0–2), already convolved with the cosine.
    pub irradiance_sh: [[f32; 3]; 9],
}

impl Environment {
    /// The inputs of the precomputation (generated sources at 1024 x 512).
    pub fn inputs(&self) -> EnvInputs {
        let full = self.source.image(1024);
        let small = full.downsampled(PREFILTER_SOURCE_WIDTH);
        EnvInputs {
            irradiance_sh: project_sh(&small.downsampled(128)),
            background: full.downsampled(2048),
            small,
        }
    }

    /// Precomputes what the environment pass reads, all on the CPU: the reference the GPU's
    /// precomputation (`render::environment`, the same sampling) is tested against.
    pub fn precompute(&self) -> EnvMaps {
        let inputs = self.inputs();
        let prefiltered = (0..LEVELS)
            .map(|i| {
                let r = i as f64 / (LEVELS - 1) as f64;
                prefilter(&inputs.small, r, prefilter_samples(i))
            })
            .collect();
        EnvMaps {
            irradiance_sh: inputs.irradiance_sh,
            background: inputs.background,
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
            let e = irradiance(&maps.irradiance_sh, n);
            assert!((e.x - PI).abs() < 0.01 * PI, "{e}");
        }
        for level in &maps.prefiltered {
            assert!(level.texels.iter().all(|t| (t[0] - 1.0).abs() < 1e-4));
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
