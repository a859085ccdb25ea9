//! The irradiance map: the map convolved with the cosine lobe, on the CPU.

use super::chain::texel_solid_angle;
use super::{luminance, parallel_rows, rgb, texel_direction, EnvImage};
use glam::DVec3;

/// Width of the irradiance map (height half of it).
pub const IRRADIANCE_WIDTH: u32 = 64;
/// Width of the copy the irradiance's convolution sums over (the brightest texels of the full
/// map are summed apart, at their own direction: [`HOT_TEXELS`]).
pub const IRRADIANCE_SOURCE_WIDTH: u32 = 128;
/// How many of the map's most powerful texels the irradiance sums at full resolution.
pub const HOT_TEXELS: usize = 1024;

/// direction, the rest through a [`IRRADIANCE_SOURCE_WIDTH`]-wide copy (its texels' power at
/// their centres). Exact to the quadrature: no ringing, never negative.
pub fn irradiance_map(level0: &EnvImage) -> EnvImage {
    let (w, h) = (level0.width as usize, level0.height as usize);
    // The hot texels: the largest powers (radiance times solid angle).
    let mut powers: Vec<(f64, usize)> = (0..w * h)
        .map(|i| {
            (
                luminance(&level0.texels[i]) * texel_solid_angle(i / w, w, h),
                i,
            )
        })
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
            let p = rgb(t) * omega;
            if hot[y * w + x] {
                let d = texel_direction(x, y, w, h);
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
                let d = texel_direction(x, y, cw, ch);
                points.push((d, p));
            }
        }
    }
    let width = IRRADIANCE_WIDTH;
    let height = (width / 2) as usize;
    let rows: Vec<Vec<[f32; 3]>> = parallel_rows(height, |y| {
        (0..width as usize)
            .map(|x| {
                let n = texel_direction(x, y, width as usize, height);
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
