//! A map's sun: found, taken out of the map and measured, to be lit apart.

use super::chain::texel_solid_angle;
use super::{luminance, rgb, texel_direction, EnvImage};
use glam::DVec3;
use std::f64::consts::PI;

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
/// A bright region reaching past this share of the search's radius is a large source (a
/// window, a soft box), not a sun: the maps keep it.
pub const MAX_SUN_EXTENT: f64 = 0.75;

/// Finds `level0`'s sun, if it has one, and replaces its texels by the sky just around it
/// (the mean of the texels 1.5–2.5 times as far out as the sun's extent): the residual map
/// and the sun together hold the map's power.
pub fn extract_sun(level0: &EnvImage) -> (EnvImage, Option<Sun>) {
    let (w, h) = (level0.width as usize, level0.height as usize);
    let texel_dir = |i: usize| texel_direction(i % w, i / w, w, h);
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
    // The rows the search and the ring of sky around the sun can reach (the ring's outer
    // edge at most 2.5 times the largest extent a sun may have, plus two texels).
    let theta = centre.y.clamp(-1.0, 1.0).acos();
    let texel_angle = PI / h as f64;
    let max_extent = MAX_SUN_EXTENT * SUN_SEARCH_DEG.to_radians();
    let reach =
        (2.5 * max_extent + 2.0 * texel_angle).max(SUN_SEARCH_DEG.to_radians()) + texel_angle;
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
    // Bright out to the search's edge: not a sun.
    if extent > max_extent {
        return (level0.clone(), None);
    }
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
                fill += rgb(t) * omega;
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
        let above = (rgb(t) - fill).max(DVec3::ZERO);
        irradiance += above * omega;
        direction += texel_dir(i) * (above.x + above.y + above.z) * omega;
        omega_sum += omega;
        let kept = rgb(t).min(fill);
        residual.texels[i] = kept.as_vec3().to_array();
    }
    let sun = Sun {
        direction: direction.try_normalize().unwrap_or(centre),
        irradiance,
        radius: (omega_sum / PI).sqrt(),
    };
    (residual, Some(sun))
}
