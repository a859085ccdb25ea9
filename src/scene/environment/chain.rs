//! The map as the GPU keeps it: at a power-of-two width, and its mip chain, each level the
//! solid-angle-weighted mean of the one below (the background, the mirror, the prefilter's
//! source); GL's trilinear lookup of it, on the CPU.

use super::EnvImage;
use glam::DVec3;
use std::f64::consts::PI;

/// The map as used is a power of two wide, at most this (an 8k map is box-filtered to it):
/// the background, the mirror and the prefilter's source.
pub const MAX_SOURCE_WIDTH: u32 = 4096;
/// ... and at least this (a smaller map is resampled up to it, bilinearly).
pub const MIN_SOURCE_WIDTH: u32 = 64;

/// The solid angle of a texel of row `y` of a map `width` x `height`.
pub(super) fn texel_solid_angle(y: usize, width: usize, height: usize) -> f64 {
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
#[cfg(test)]
mod tests {
    use super::super::levels::{level_alpha, level_widths};
    use super::*;

    #[test]
    fn the_chain_and_the_levels_have_the_documented_sizes() {
        let odd = EnvImage::from_fn("odd", 300, |_| DVec3::ONE);
        assert_eq!(source_level(&odd).width, 256);
        let tiny = EnvImage::from_fn("tiny", 8, |_| DVec3::ONE);
        assert_eq!(source_level(&tiny).width, MIN_SOURCE_WIDTH);
        let chain = mip_chain(source_level(&odd));
        assert_eq!(chain.last().map(|l| (l.width, l.height)), Some((2, 1)));
        assert_eq!(level_widths(1024), vec![512, 256, 128, 64, 32, 16]);
        assert_eq!(level_widths(4096), vec![1024, 512, 256, 128, 64, 32, 16]);
        assert_eq!(level_widths(64), vec![32, 16]);
        assert_eq!(level_alpha(16), 1.0);
    }
}
