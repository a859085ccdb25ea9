//! The prefiltered chain's shape: its levels' widths and α, the samples per texel, the
//! split-sum table's size — what the GPU's precompute (stages 1 and 2 of environment.frag)
//! and its CPU mirror (`reference::environment`) share.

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
