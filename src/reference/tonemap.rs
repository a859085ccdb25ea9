//! The CPU mirror of `shaders/tonemap.glsl` and `shaders/tonemap.frag`: every tone-mapping
//! operator, in f64, on an already exposed linear colour (`L · exposure`), giving display-linear
//! values in 0..1 (the gamma or sRGB encoding comes after). Tests compare the GPU's bytes with
//! these, and these with values worked from each operator's published definition.

use crate::scene::ToneMapper;
use glam::{DMat3, DVec3};

/// The paper's `1 − exp(−x)`.
pub fn paper(x: DVec3) -> DVec3 {
    DVec3::ONE - (-x).exp()
}

/// Reinhard et al. 2002, eq. 4, per channel: `x (1 + x / w²) / (1 + x)`; `w` maps to 1.
pub fn reinhard(x: DVec3, white: f64) -> DVec3 {
    x * (DVec3::ONE + x / (white * white)) / (DVec3::ONE + x)
}

/// Narkowicz's 2015 fit of the ACES filmic curve.
pub fn aces(x: DVec3) -> DVec3 {
    let (a, b, c, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
    ((x * (a * x + b)) / (x * (c * x + d) + e)).clamp(DVec3::ZERO, DVec3::ONE)
}

/// Khronos PBR Neutral (KhronosGroup/ToneMapping, PBR_Neutral), as its sample GLSL computes it.
pub fn pbr_neutral(c: DVec3) -> DVec3 {
    const START_COMPRESSION: f64 = 0.8 - 0.04;
    const DESATURATION: f64 = 0.15;
    let x = c.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - offset;
    let peak = c.max_element();
    if peak < START_COMPRESSION {
        return c;
    }
    let d = 1.0 - START_COMPRESSION;
    let new_peak = 1.0 - d * d / (peak + d - START_COMPRESSION);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c.lerp(DVec3::splat(new_peak), g)
}

/// AgX's inset matrix (Rec. 709 in), columns as in the minimal GLSL.
const AGX_INSET: [f64; 9] = [
    0.842479062253094,
    0.0423282422610123,
    0.0423756549057051,
    0.0784335999999992,
    0.878468636469772,
    0.0784336,
    0.0792237451477643,
    0.0791661274605434,
    0.879142973793104,
];
/// Its outset (inverse) matrix, columns.
const AGX_OUTSET: [f64; 9] = [
    1.19687900512017,
    -0.0528968517574562,
    -0.0529716355144438,
    -0.0980208811401368,
    1.15190312990417,
    -0.0980434501171241,
    -0.0990297440797205,
    -0.0989611768448433,
    1.15107367264116,
];
/// The log2 range AgX encodes, in EV around 0.18.
pub const AGX_MIN_EV: f64 = -12.47393;
/// See [`AGX_MIN_EV`].
pub const AGX_MAX_EV: f64 = 4.026069;

/// The polynomial fit of AgX's default contrast sigmoid (mean squared error 3.7·10⁻⁶).
fn agx_contrast(x: DVec3) -> DVec3 {
    let x2 = x * x;
    let x4 = x2 * x2;
    15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x
        - DVec3::splat(0.00232)
}

/// AgX, base look, display-linear out (the 2.2 power the encoding undoes).
pub fn agx(x: DVec3) -> DVec3 {
    let inset = DMat3::from_cols_array(&AGX_INSET) * x;
    let ev = inset
        .max(DVec3::splat(1e-30))
        .to_array()
        .map(|v| v.log2().clamp(AGX_MIN_EV, AGX_MAX_EV));
    let t = (DVec3::from_array(ev) - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
    let encoded = DMat3::from_cols_array(&AGX_OUTSET) * agx_contrast(t);
    encoded.max(DVec3::ZERO).powf(2.2).min(DVec3::ONE)
}

/// `op` on an exposed colour `x`, display-linear, clamped to 0..1.
pub fn map(op: ToneMapper, x: DVec3, white: f64) -> DVec3 {
    let x = x.max(DVec3::ZERO);
    let y = match op {
        ToneMapper::Paper => paper(x),
        ToneMapper::Reinhard => reinhard(x, white),
        ToneMapper::Aces => aces(x),
        ToneMapper::PbrNeutral => pbr_neutral(x),
        ToneMapper::Agx => agx(x),
        ToneMapper::Linear => x,
    };
    y.clamp(DVec3::ZERO, DVec3::ONE)
}

/// The final pass's output bytes (RGBA8 target, power-law `gamma`) for luminance `l`.
pub fn bytes(op: ToneMapper, l: DVec3, exposure: f64, white: f64, gamma: f64) -> [u8; 3] {
    map(op, l * exposure, white)
        .to_array()
        .map(|c| (255.0 * c.powf(1.0 / gamma).clamp(0.0, 1.0)).round() as u8)
}

pub use crate::color::{linear_to_srgb, srgb_to_linear};

/// The final pass for one channel, as tonemap.frag with an RGBA8 target: the output byte for
/// luminance `l`. `gamma = None` is the sRGB curve.
pub fn tonemap_byte(l: f64, exposure: f64, gamma: Option<f64>) -> u8 {
    let c = 1.0 - (-l * exposure).exp();
    let e = match gamma {
        Some(g) => c.powf(1.0 / g),
        None => linear_to_srgb(c),
    };
    (255.0 * e.clamp(0.0, 1.0)).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tonemap_bytes_reach_both_ends() {
        assert_eq!(tonemap_byte(0.0, 0.1, Some(2.2)), 0);
        assert_eq!(tonemap_byte(1e9, 0.1, None), 255);
    }
    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// Reinhard 2002, eq. 4, worked by hand: the white point maps to exactly 1, and with a
    /// white point of 4, x = 1 gives 1 · (1 + 1/16) / 2 = 0.53125.
    #[test]
    fn reinhard_matches_its_paper() {
        assert!(close(reinhard(DVec3::splat(4.0), 4.0).x, 1.0, 1e-12));
        assert!(close(reinhard(DVec3::splat(1.0), 4.0).x, 0.53125, 1e-12));
        assert!(close(reinhard(DVec3::splat(0.5), 1e9).x, 1.0 / 3.0, 1e-9));
    }

    /// Narkowicz 2015 ("ACES Filmic Tone Mapping Curve"), his constants worked by hand:
    /// f(1) = 2.54 / 3.16, f(0.18) = 0.086724 / 0.324932, and the curve saturates.
    #[test]
    fn aces_matches_narkowiczs_fit() {
        assert!(close(aces(DVec3::ONE).x, 2.54 / 3.16, 1e-12));
        assert!(close(aces(DVec3::splat(0.18)).x, 0.086724 / 0.324932, 1e-9));
        assert_eq!(aces(DVec3::splat(100.0)).x, 1.0);
        assert_eq!(aces(DVec3::ZERO).x, 0.0);
    }

    /// The PBR Neutral specification (KhronosGroup/ToneMapping, PBR_Neutral/README.md), in its
    /// own notation — f, p, p_n, g, and c_out = (c − f)·(p_n/p)·g + p_n·(1 − g) above K_s —
    /// against the sample GLSL's form used above. Also the spec's promise: a colour whose
    /// channels lie in [0.08, 0.8] comes out less exactly 0.04.
    #[test]
    fn pbr_neutral_matches_its_specification() {
        let (f90, ks, kd) = (0.04, 0.8 - 0.04, 0.15);
        let spec = |c: DVec3| {
            let x = c.min_element();
            let f = if x <= 2.0 * f90 {
                x - x * x / (4.0 * f90)
            } else {
                f90
            };
            let p = (c - f).max_element();
            if p <= ks {
                return c - f;
            }
            let pn = 1.0 - (1.0 - ks) * (1.0 - ks) / (p + 1.0 - 2.0 * ks);
            let g = 1.0 / (kd * (p - pn) + 1.0);
            (c - f) * (pn / p) * g + DVec3::splat(pn) * (1.0 - g)
        };
        for c in [
            DVec3::new(0.3, 0.5, 0.7),
            DVec3::new(0.01, 0.05, 0.2),
            DVec3::new(2.0, 0.5, 0.1),
            DVec3::new(10.0, 10.0, 10.0),
            DVec3::new(0.9, 0.02, 0.0),
        ] {
            let (a, b) = (pbr_neutral(c), spec(c));
            assert!(
                (a - b).abs().max_element() < 1e-12,
                "{c}: {a} vs the spec's {b}"
            );
        }
        let c = DVec3::new(0.1, 0.4, 0.79);
        assert!((pbr_neutral(c) - (c - 0.04)).abs().max_element() < 1e-12);
    }

    /// AgX's published pivot: mid grey 0.18 sits at 0.60606 of the log2 range
    /// (= 12.47393 / 16.5) and the base look encodes it to about 0.18^(1/2.4) = 0.4894
    /// (EaryChow's AgX, the one Blender ships, states both). The polynomial fit lands within
    /// 0.01 of that; black stays black, and it saturates.
    #[test]
    fn agx_keeps_its_published_pivot() {
        let pivot = (0.18f64.log2() - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
        assert!(close(pivot, 0.60606, 1e-4), "{pivot}");
        let encoded = agx(DVec3::splat(0.18)).x.powf(1.0 / 2.2);
        assert!(close(encoded, 0.18f64.powf(1.0 / 2.4), 0.01), "{encoded}");
        assert!(agx(DVec3::ZERO).max_element() < 1e-4);
        assert!(agx(DVec3::splat(1e4)).min_element() > 0.95);
    }

    #[test]
    fn every_operator_is_monotonic_and_bounded() {
        for op in [
            ToneMapper::Paper,
            ToneMapper::Reinhard,
            ToneMapper::Aces,
            ToneMapper::PbrNeutral,
            ToneMapper::Agx,
            ToneMapper::Linear,
        ] {
            let mut last = -1.0;
            for i in 0..=200 {
                let x = 10f64.powf(-3.0 + 6.0 * i as f64 / 200.0);
                let y = map(op, DVec3::splat(x), 4.0).x;
                assert!(
                    (0.0..=1.0).contains(&y) && y >= last - 1e-12,
                    "{op}: f({x}) = {y} after {last}"
                );
                last = y;
            }
        }
    }
}
