//! The CPU mirror of `shaders/brdf.glsl`: the same functions, names and argument order, in f64.
//! Tests render on the GPU and compare every pixel against these (see `tests/`); a change to one
//! side without the other fails them.

use glam::DVec3;
use std::f64::consts::PI;

/// As `MIN_ROUGHNESS` in brdf.glsl.
pub const MIN_ROUGHNESS: f64 = 0.03;

/// GGX / Trowbridge-Reitz normal distribution, α = roughness².
pub fn d_ggx(no_h: f64, roughness: f64) -> f64 {
    let a = roughness * roughness;
    let a2 = a * a;
    let d = no_h * no_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// Schlick-GGX masking for one direction, k = (r + 1)² / 8.
pub fn g_schlick_ggx(no_x: f64, roughness: f64) -> f64 {
    let k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
    no_x / (no_x * (1.0 - k) + k)
}

/// Smith's separable geometry term.
pub fn g_smith(no_v: f64, no_l: f64, roughness: f64) -> f64 {
    g_schlick_ggx(no_v, roughness) * g_schlick_ggx(no_l, roughness)
}

/// Schlick's Fresnel.
pub fn f_schlick(vo_h: f64, f0: DVec3) -> DVec3 {
    f0 + (DVec3::ONE - f0) * (1.0 - vo_h).powi(5)
}

/// Lambertian diffuse.
pub fn fd_lambert(albedo: DVec3) -> DVec3 {
    albedo / PI
}

/// `f(l, v) · NoL` for unit `n`, `v`, `l` (pointing away from the surface), as
/// `surface_shading` in brdf.glsl.
pub fn surface_shading(
    n: DVec3,
    v: DVec3,
    l: DVec3,
    albedo: DVec3,
    metalness: f64,
    roughness: f64,
) -> DVec3 {
    let (diffuse, specular) = surface_shading_lobes(n, v, l, albedo, metalness, roughness);
    diffuse + specular
}

/// The Blinn-Phong parameters converted from the metalness workflow, as `phong_params` in
/// brdf.glsl (which says where each conversion comes from): (diffuse colour, specular colour,
/// exponent).
pub fn phong_params(albedo: DVec3, metalness: f64, roughness: f64) -> (DVec3, DVec3, f64) {
    let alpha = roughness.clamp(MIN_ROUGHNESS, 1.0).powi(2);
    let exponent = 2.0 / (alpha * alpha) - 2.0;
    let diffuse = albedo * (1.0 - metalness);
    let f0 = DVec3::splat(0.04).lerp(albedo, metalness);
    (diffuse, f0, exponent)
}

/// Normalised Blinn-Phong with the given parameters, as `blinn_phong` in brdf.glsl:
/// (diffuse, specular), each × NoL.
pub fn blinn_phong(
    n: DVec3,
    v: DVec3,
    l: DVec3,
    kd: DVec3,
    ks: DVec3,
    exponent: f64,
) -> (DVec3, DVec3) {
    let h = (v + l).try_normalize().unwrap_or(n);
    let nol = n.dot(l).clamp(0.0, 1.0);
    let noh = n.dot(h).clamp(0.0, 1.0);
    let diffuse = kd / PI;
    let specular = ks * (exponent + 8.0) / (8.0 * PI) * noh.powf(exponent);
    (diffuse * nol, specular * nol)
}

/// Blinn-Phong with parameters converted from the metalness workflow, as `phong_shading` in
/// brdf.glsl: (diffuse, specular), each × NoL.
pub fn phong_shading(
    n: DVec3,
    v: DVec3,
    l: DVec3,
    albedo: DVec3,
    metalness: f64,
    roughness: f64,
) -> (DVec3, DVec3) {
    let (kd, ks, exponent) = phong_params(albedo, metalness, roughness);
    blinn_phong(n, v, l, kd, ks, exponent)
}

/// Every factor of the BRDF for one light direction, as `BrdfTerms` in brdf.glsl (the BRDF
/// term views show these).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terms {
    /// Distribution.
    pub d: f64,
    /// Geometry (masking-shadowing).
    pub g: f64,
    /// Fresnel.
    pub f: DVec3,
    /// Diffuse weight (1 − F)(1 − metalness).
    pub k_d: DVec3,
    /// kD · albedo / π.
    pub diffuse: DVec3,
    /// D G F / (4 NoV NoL + 0.001).
    pub specular: DVec3,
    /// The light's incidence cosine.
    pub no_l: f64,
}

/// The BRDF's factors, as `brdf_terms` in brdf.glsl.
pub fn terms(n: DVec3, v: DVec3, l: DVec3, albedo: DVec3, metalness: f64, roughness: f64) -> Terms {
    let roughness = roughness.clamp(MIN_ROUGHNESS, 1.0);
    // As brdf.glsl: a vanishing V + L takes H = N, and every cosine is clamped to 0..=1.
    let vl = v + l;
    let h = if vl.length_squared() > 1e-12 {
        vl.normalize()
    } else {
        n
    };
    let no_v = n.dot(v).clamp(0.0, 1.0);
    let no_l = n.dot(l).clamp(0.0, 1.0);
    let no_h = n.dot(h).clamp(0.0, 1.0);
    let vo_h = v.dot(h).clamp(0.0, 1.0);
    let f0 = DVec3::splat(0.04).lerp(albedo, metalness);
    let d = d_ggx(no_h, roughness);
    let g = g_smith(no_v, no_l, roughness);
    let f = f_schlick(vo_h, f0);
    let k_d = (DVec3::ONE - f) * (1.0 - metalness);
    Terms {
        d,
        g,
        f,
        k_d,
        diffuse: k_d * fd_lambert(albedo),
        specular: d * g * f / (4.0 * no_v * no_l + 0.001),
        no_l,
    }
}

/// The two terms of [`surface_shading`] apart: (diffuse, specular), each already × NoL.
pub fn surface_shading_lobes(
    n: DVec3,
    v: DVec3,
    l: DVec3,
    albedo: DVec3,
    metalness: f64,
    roughness: f64,
) -> (DVec3, DVec3) {
    let t = terms(n, v, l, albedo, metalness, roughness);
    (t.diffuse * t.no_l, t.specular * t.no_l)
}

/// The directional albedo of the BRDF for view direction `v` (unit, with `n = +Z`): the
/// fraction of light arriving from all directions that leaves towards `v`,
/// ∫ f(l, v) · NoL dω_l. Each lobe is integrated with its own stratified `samples`² grid:
/// the diffuse lobe over cosine-distributed directions, the specular lobe over GGX-distributed
/// half vectors (so that even roughness 0.05, a lobe a few degrees wide, is resolved).
pub fn directional_albedo(
    v: DVec3,
    albedo: DVec3,
    metalness: f64,
    roughness: f64,
    samples: u32,
) -> DVec3 {
    let n = DVec3::Z;
    let r = roughness.clamp(MIN_ROUGHNESS, 1.0);
    let a2 = (r * r) * (r * r);
    let count = (samples * samples) as f64;
    let mut diffuse = DVec3::ZERO;
    let mut specular = DVec3::ZERO;
    for i in 0..samples {
        for j in 0..samples {
            let u1 = (i as f64 + 0.5) / samples as f64;
            let u2 = (j as f64 + 0.5) / samples as f64;
            let phi = 2.0 * PI * u2;
            // Diffuse: cosine-weighted l, pdf = NoL / π.
            let (sin_l, cos_l) = (u1.sqrt(), (1.0 - u1).sqrt());
            let l = DVec3::new(sin_l * phi.cos(), sin_l * phi.sin(), cos_l);
            let (d, _) = surface_shading_lobes(n, v, l, albedo, metalness, roughness);
            diffuse += d / (cos_l / PI);
            // Specular: GGX-distributed h, pdf(h) = D·NoH, pdf(l) = D·NoH / (4·VoH).
            let cos_h = ((1.0 - u1) / (1.0 + (a2 - 1.0) * u1)).sqrt();
            let sin_h = (1.0 - cos_h * cos_h).max(0.0).sqrt();
            let h = DVec3::new(sin_h * phi.cos(), sin_h * phi.sin(), cos_h);
            let vo_h = v.dot(h);
            if vo_h <= 0.0 {
                continue;
            }
            let l = 2.0 * vo_h * h - v;
            if l.z <= 0.0 {
                continue;
            }
            let pdf_l = d_ggx(cos_h, r) * cos_h / (4.0 * vo_h);
            let (_, s) = surface_shading_lobes(n, v, l, albedo, metalness, roughness);
            specular += s / pdf_l;
        }
    }
    (diffuse + specular) / count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_have_their_textbook_values() {
        // D integrates to 1 over projected solid angle: at NoH = 1 with roughness 1 it is 1/π.
        assert!((d_ggx(1.0, 1.0) - 1.0 / PI).abs() < 1e-12);
        // G is 1 head-on whatever k.
        assert!((g_smith(1.0, 1.0, 0.5) - 1.0).abs() < 1e-12);
        // Fresnel: F0 head-on, 1 at grazing.
        assert_eq!(f_schlick(1.0, DVec3::splat(0.04)), DVec3::splat(0.04));
        assert_eq!(f_schlick(0.0, DVec3::splat(0.04)), DVec3::ONE);
        // Metals have no diffuse term; dielectrics have one.
        let n = DVec3::Z;
        let l = DVec3::new(0.6, 0.0, 0.8);
        let v = DVec3::new(-0.6, 0.0, 0.8);
        let (d, s) = surface_shading_lobes(n, v, l, DVec3::ONE, 1.0, 0.5);
        assert_eq!(d, DVec3::ZERO);
        assert!(s.x > 0.0);
        let (d, _) = surface_shading_lobes(n, v, l, DVec3::ONE, 0.0, 0.5);
        assert!(d.x > 0.0);
    }
}

#[cfg(test)]
mod energy {
    use super::*;

    const ROUGHNESS: [f64; 9] = [0.05, 0.075, 0.1, 0.2, 0.3, 0.5, 0.7, 0.85, 1.0];
    const COS_V: [f64; 9] = [1.0, 0.9, 0.7, 0.5, 0.35, 0.25, 0.19, 0.1, 0.02];

    fn worst(albedo: f64, metalness: f64) -> (f64, f64, f64) {
        let mut worst = (0.0, 0.0, 0.0);
        for &roughness in &ROUGHNESS {
            for &cos_v in &COS_V {
                let v = DVec3::new((1.0f64 - cos_v * cos_v).sqrt(), 0.0, cos_v);
                let e = directional_albedo(v, DVec3::splat(albedo), metalness, roughness, 256);
                if e.max_element() > worst.0 {
                    worst = (e.max_element(), roughness, cos_v);
                }
            }
        }
        worst
    }

    /// Energy conservation: whatever the view angle and roughness (0.05..1), the BRDF reflects
    /// at most what arrives — for metals of any albedo, and for dielectrics of any real albedo
    /// (the brightest, fresh snow, is about 0.9).
    #[test]
    fn directional_albedo_never_exceeds_one() {
        let (metal, r, c) = worst(1.0, 1.0);
        assert!(
            metal <= 1.0,
            "white metal reflects {metal} at roughness {r}, NoV {c}"
        );
        assert!(
            metal > 0.9,
            "a white metal reflects nearly everything ({metal})"
        );
        let (dielectric, r, c) = worst(0.9, 0.0);
        assert!(
            dielectric <= 1.0,
            "dielectric reflects {dielectric} at roughness {r}, NoV {c}"
        );
    }

    /// What the paper's model does beyond that: kD = 1 − F(VoH) does not account for all the
    /// light the specular lobe takes at grazing angles, so a dielectric of albedo 1 (which no
    /// real material has) reflects up to ~9% more than it receives, at roughness 0.05 and
    /// NoV ≈ 0.19. Pinned here so that a change of the BRDF shows up; see docs/frame.md.
    #[test]
    fn a_white_dielectric_overshoots_as_documented() {
        let (e, r, c) = worst(1.0, 0.0);
        assert!((1.08..1.10).contains(&e), "{e} at roughness {r}, NoV {c}");
        assert_eq!((r, c), (0.05, 0.19));
    }

    /// The integrator is right on a case with a known answer: a black dielectric reflects only
    /// its Fresnel part, which head-on is close to F0 = 0.04.
    #[test]
    fn the_integrator_gives_known_values() {
        let e = directional_albedo(DVec3::Z, DVec3::ZERO, 0.0, 0.05, 256);
        assert!((e.x - 0.04).abs() < 0.01, "{e}");
        // More samples change nothing: it has converged.
        let e2 = directional_albedo(DVec3::new(0.6, 0.0, 0.8), DVec3::ONE, 0.0, 0.3, 128);
        let e4 = directional_albedo(DVec3::new(0.6, 0.0, 0.8), DVec3::ONE, 0.0, 0.3, 512);
        assert!((e2 - e4).abs().max_element() < 1e-3, "{e2} vs {e4}");
    }
}
