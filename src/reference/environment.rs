//! The CPU mirror of the environment pass's precompute, `shaders/environment.frag`: stage 1's
//! prefiltered chain (filtered importance sampling of the paper's GGX lobe), stage 2's
//! split-sum table, and the pass's lookup of the chain — what the tests compare the GPU's
//! maps with.

use crate::scene::environment::{
    ggx_half, hammersley, level_alpha, level_widths, parallel_rows, prefilter_samples,
    sample_chain, texel_direction, EnvImage, EnvInputs, Environment, LUT_SAMPLES, LUT_SIDE,
    PREFILTER_LOD_BIAS,
};
use glam::DVec3;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Everything the environment pass reads, precomputed on the CPU.
#[derive(Clone, Debug)]
pub struct EnvMaps {
    /// The inputs: the map's chain, the irradiance, the scale.
    pub inputs: EnvInputs,
    /// The prefiltered radiance, level `j` [`first_level_width`](crate::scene::environment::first_level_width) / 2^j wide, filtered at
    /// α = [`LOBE_TEXELS`](crate::scene::environment::LOBE_TEXELS) / its width.
    pub prefiltered: Vec<EnvImage>,
    /// The split sum's (scale, bias) of F0, n·v across, roughness down, `LUT_SIDE`².
    pub lut: Vec<[f32; 2]>,
}
/// Precomputes what the environment pass reads, all on the CPU: the reference the GPU's
/// precomputation (`render::environment`, the same sampling) is tested against.
pub fn precompute(env: &Environment) -> EnvMaps {
    let inputs = env.inputs();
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
    let r = alpha.sqrt().clamp(super::brdf::MIN_ROUGHNESS, 1.0);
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
            let pdf = super::brdf::d_ggx(noh, r) / 4.0;
            let omega_s = 1.0 / (samples as f64 * pdf);
            let sin_theta = (1.0 - l.y * l.y).max(0.0).sqrt().max(1.0 / h0);
            let omega_p = (2.0 * PI / w0) * (PI / h0) * sin_theta;
            let lod = (0.5 * (omega_s / omega_p).log2() + bias).max(0.0);
            // With n = v, D G F / (4 n·v n·l) n·l over l's density D / 4 is G(n·l) F: each
            // sample weighs the paper's shadowing G1(n·l) (F left to the table).
            let w = super::brdf::g_schlick_ggx(nol, r);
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
        let alpha = roughness.clamp(super::brdf::MIN_ROUGHNESS, 1.0).powi(2);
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
    let r = roughness.clamp(super::brdf::MIN_ROUGHNESS, 1.0);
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
        let g = super::brdf::g_smith(nov, nol, r);
        let g_vis = g * voh / (noh * nov).max(1e-12);
        let fc = (1.0 - voh).powi(5);
        a_sum += (1.0 - fc) * g_vis;
        b_sum += fc * g_vis;
    }
    (a_sum / samples as f64, b_sum / samples as f64)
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

    /// The split sum against the brute-force directional albedo of the paper's specular lobe
    /// (`brdf::directional_albedo`, a metal of albedo 1: its specular part alone).
    #[test]
    fn the_split_sum_is_the_papers_specular_albedo() {
        for r in [0.2, 0.5, 1.0] {
            for nov in [0.2, 0.6, 0.95] {
                let (a, b) = split_sum(nov, r, 4096);
                let v = DVec3::new((1.0 - nov * nov).sqrt(), 0.0, nov);
                let cpu = super::super::brdf::directional_albedo(v, DVec3::ONE, 1.0, r, 96).x;
                assert!(
                    ((a + b) - cpu).abs() < 0.02 * cpu.max(0.1),
                    "r {r} n·v {nov}: {} vs {cpu}",
                    a + b
                );
            }
        }
    }

    #[test]
    fn a_uniform_environment_has_irradiance_pi_and_a_flat_prefilter() {
        let env = Environment::new(crate::scene::environment::EnvSource::Uniform([1.0; 3]));
        let maps = precompute(&env);
        for n in [DVec3::Y, DVec3::X, DVec3::new(0.3, -0.7, 0.2).normalize()] {
            let e = maps.inputs.irradiance.sample(n);
            assert!((e.x - PI).abs() < 0.01 * PI, "{e}");
        }
        for level in maps.prefiltered.iter().chain(&maps.inputs.chain) {
            assert!(level.texels.iter().all(|t| (t[0] - 1.0).abs() < 1e-4));
        }
        assert_eq!(maps.inputs.scale, 1.0);
    }
}
