//! The CPU mirror of the GPU's prefiltered chain (stage 1 of environment.frag: filtered
//! importance sampling of the paper's GGX lobe) and of its split-sum table (stage 2), and of
//! the pass's lookup of the chain.

use super::{parallel_rows, sample_chain, texel_direction, EnvImage, EnvMaps};
use glam::DVec3;
use std::f64::consts::PI;
use std::path::PathBuf;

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
/// Side of the split-sum table (n·v across, roughness down).
pub const LUT_SIDE: usize = 32;
/// Samples per split-sum table entry.
pub const LUT_SAMPLES: u32 = 1024;

/// The width of the first prefiltered level for a source `source_width` wide.
pub fn first_level_width(source_width: u32) -> u32 {
    (source_width / 2).min(MAX_FIRST_LEVEL_WIDTH)
}

/// The number of prefiltered levels for a source `source_width` wide (at least 32 wide).
pub fn level_count(source_width: u32) -> u32 {
    (first_level_width(source_width) / LOBE_TEXELS)
        .max(1)
        .ilog2()
        + 1
}

/// The widths of the prefiltered levels: from [`first_level_width`] halving to [`LOBE_TEXELS`].
pub fn level_widths(source_width: u32) -> Vec<u32> {
    (0..level_count(source_width))
        .map(|j| first_level_width(source_width) >> j)
        .collect()
}

/// The α (roughness²) a level `width` wide is filtered at.
pub fn level_alpha(width: u32) -> f64 {
    LOBE_TEXELS as f64 / width as f64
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
                let n = texel_direction(x, y, width as usize, height);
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
