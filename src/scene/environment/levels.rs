//! The prefiltered chain's shape: its levels' widths and α, the samples per texel, the
//! split-sum table's size — what the GPU's precompute (stages 1 and 2 of environment.frag)
//! and its CPU mirror (`reference::environment`) share — and the prefilter's samples, the
//! same at every texel, tabulated for the GPU.

use glam::DVec3;
use std::f64::consts::PI;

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
    (65536 / width.max(1)).clamp(64, MAX_PREFILTER_SAMPLES)
}
/// The most samples a prefiltered texel takes: the size of stage 1's table in
/// environment.frag (1024 vec4, the 16 KiB every GL 3.3 uniform block may hold).
pub const MAX_PREFILTER_SAMPLES: u32 = 1024;
/// The lod bias of the filtered importance sampling: 0. Křivánek & Colbert's +1 (footprints
/// four times the sample's share) blurs the lobe: at 64 samples it triples the error (4.6 →
/// 15% at α = 1/16, 11 → 39% at α = 1); with the sun taken out ([`extract_sun`](super::extract_sun)) nothing is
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
pub fn hammersley(i: u32, n: u32) -> (f64, f64) {
    (
        i as f64 / n as f64,
        (i.reverse_bits() as f64) / 4294967296.0,
    )
}

/// A GGX half vector around +Z for α from the unit square point (a, b), drawn with density
/// D(h) (n·h).
pub fn ggx_half(a: f64, b: f64, alpha: f64) -> DVec3 {
    let phi = 2.0 * PI * a;
    let cos_t = ((1.0 - b) / (1.0 + (alpha * alpha - 1.0) * b)).sqrt();
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    DVec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
}

/// The smallest roughness the prefilter's lobe takes (`MIN_ROUGHNESS` of brdf.glsl).
const PREFILTER_MIN_ROUGHNESS: f64 = 0.03;

/// The prefilter's samples for the level `width` wide, as stage 1 of environment.frag reads
/// them: they do not depend on the texel (its frame turns them), so the GPU reads them instead
/// of drawing each again at every texel. Of the [`prefilter_samples`] half vectors h of the
/// Hammersley set around +Z at the level's α, those whose mirror direction l is above the
/// horizon (n·l = 2 (n·h)² − 1 > 0): h, and the part of the sample's lod that is the same
/// everywhere, ½ log₂ ω_s + bias, with ω_s = 1 / (N pdf) its share of the lobe and
/// pdf = D(h) / 4 the density of l (the paper's GGX D, N all the samples drawn).
pub fn prefilter_table(width: u32) -> Vec<[f32; 4]> {
    let n = prefilter_samples(width);
    let r = level_alpha(width)
        .sqrt()
        .clamp(PREFILTER_MIN_ROUGHNESS, 1.0);
    let a2 = (r * r) * (r * r);
    (0..n)
        .filter_map(|i| {
            let (a, b) = hammersley(i, n);
            let h = ggx_half(a, b, r * r);
            let d = a2 / (PI * (h.z * h.z * (a2 - 1.0) + 1.0).powi(2));
            let omega_s = 1.0 / (n as f64 * d / 4.0);
            (2.0 * h.z * h.z - 1.0 > 0.0).then(|| {
                let lod = 0.5 * omega_s.log2() + PREFILTER_LOD_BIAS;
                [h.x as f32, h.y as f32, h.z as f32, lod as f32]
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prefilter_table_holds_the_samples_above_the_horizon_and_their_lods() {
        for width in [16, 64, 128, 512, 1024] {
            let table = prefilter_table(width);
            let n = prefilter_samples(width);
            assert!(
                table.len() as u32 <= n && table.len() as u32 > n / 2,
                "{width}: {}",
                table.len()
            );
            assert!(table.len() <= MAX_PREFILTER_SAMPLES as usize);
            // The first sample (a = 0, b = 0) is h = +Z itself: the lobe's centre, whose
            // pdf is D(1) / 4 = 1 / (π α²) / 4.
            let alpha = level_alpha(width).max(PREFILTER_MIN_ROUGHNESS.powi(2));
            let omega = 4.0 * PI * alpha * alpha / n as f64;
            let first = table[0];
            assert_eq!([first[0], first[1], first[2]], [0.0, 0.0, 1.0]);
            assert!(
                (first[3] as f64 - 0.5 * omega.log2()).abs() < 1e-5,
                "{width}: {first:?}"
            );
            for s in &table {
                let h = DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64);
                // (In f32: a sample at the horizon may round to just below it.)
                assert!(
                    (h.length() - 1.0).abs() < 1e-6 && 2.0 * h.z * h.z - 1.0 > -1e-6,
                    "{s:?}"
                );
                // Samples further from the centre are rarer: larger shares, larger lods.
                assert!(s[3] >= first[3] - 1e-6);
            }
        }
        // Rougher levels reject more of their samples (their lobe reaches the horizon).
        assert!(prefilter_table(16).len() < prefilter_table(1024).len() * 1024 / 64);
    }
}
