//! The generated sky (`[environment] generated = "sky"`): the analytic clear-sky model of
//! Preetham, Shirley & Smits, "A Practical Analytic Model for Daylight" (SIGGRAPH 1999) —
//! the Perez et al. (1993) luminance distribution with the paper's turbidity fits for the
//! luminance Y and the chromaticities x and y (its appendix A.2), and its zenith values — over
//! a grey ground that reflects it, with a sun disc.
//!
//! Units: the model gives cd/m² at the zenith's own scale (kcd/m²); pbr-gl's radiance has no
//! unit, so the sky is scaled to a zenith luminance of 1 (the lights' and the studio's scale).
//! The sun is a disc of half-angle [`SUN_HALF_ANGLE_DEG`] (nine times the real one, so that the
//! 256-wide map the prefilter reads resolves it) whose radiance gives it [`SUN_ILLUMINANCE`] times the
//! zenith luminance as illuminance at normal incidence — on a clear day the sun lights a
//! horizontal surface some 5–10 times more than the sky does.

use glam::DVec3;
use std::f64::consts::PI;

/// The sun disc's half-angle, in degrees.
pub const SUN_HALF_ANGLE_DEG: f64 = 2.5;
/// The sun's illuminance at normal incidence, in units of the zenith luminance.
pub const SUN_ILLUMINANCE: f64 = 20.0;
/// The range of turbidity the model was fitted for.
pub const TURBIDITY_RANGE: std::ops::RangeInclusive<f64> = 2.0..=10.0;
/// How much of the sky's light the ground reflects.
const GROUND_ALBEDO: f64 = 0.3;

/// The Perez function's coefficients A..E for one quantity, as (slope, offset) in turbidity.
type Fit = [(f64, f64); 5];

// Preetham et al. 1999, appendix A.2.
const FIT_Y: Fit = [
    (0.1787, -1.4630),
    (-0.3554, 0.4275),
    (-0.0227, 5.3251),
    (0.1206, -2.5771),
    (-0.0670, 0.3703),
];
const FIT_X: Fit = [
    (-0.0193, -0.2592),
    (-0.0665, 0.0008),
    (-0.0004, 0.2125),
    (-0.0641, -0.8989),
    (-0.0033, 0.0452),
];
const FIT_YC: Fit = [
    (-0.0167, -0.2608),
    (-0.0950, 0.0092),
    (-0.0079, 0.2102),
    (-0.0441, -1.6537),
    (-0.0109, 0.0529),
];

/// Perez et al.'s distribution at zenith angle `theta` and angle `gamma` from the sun.
fn perez(fit: &Fit, t: f64, theta: f64, gamma: f64) -> f64 {
    let [a, b, c, d, e] = fit.map(|(slope, offset)| slope * t + offset);
    (1.0 + a * (b / theta.cos().max(0.01)).exp())
        * (1.0 + c * (d * gamma).exp() + e * gamma.cos() * gamma.cos())
}

/// The zenith's chromaticity (x, y) for turbidity `t` and the sun's zenith angle `ts`.
fn zenith_chromaticity(t: f64, ts: f64) -> (f64, f64) {
    let poly = |c: [f64; 4]| c[0] * ts.powi(3) + c[1] * ts * ts + c[2] * ts + c[3];
    let x = t * t * poly([0.00166, -0.00375, 0.00209, 0.0])
        + t * poly([-0.02903, 0.06377, -0.03202, 0.00394])
        + poly([0.11693, -0.21196, 0.06052, 0.25886]);
    let y = t * t * poly([0.00275, -0.00610, 0.00317, 0.0])
        + t * poly([-0.04214, 0.08970, -0.04153, 0.00516])
        + poly([0.15346, -0.26756, 0.06670, 0.26688]);
    (x, y)
}

/// CIE xyY to linear sRGB (Rec. 709 primaries, D65).
fn xyy_to_rgb(x: f64, y: f64, lum: f64) -> DVec3 {
    let big_x = x / y * lum;
    let big_z = (1.0 - x - y) / y * lum;
    DVec3::new(
        3.2406 * big_x - 1.5372 * lum - 0.4986 * big_z,
        -0.9689 * big_x + 1.8758 * lum + 0.0415 * big_z,
        0.0557 * big_x - 0.2040 * lum + 1.0570 * big_z,
    )
    .max(DVec3::ZERO)
}

/// The sky's radiance (linear sRGB, zenith luminance 1) in unit direction `d` (Y up), the sun
/// towards unit `sun`, at `turbidity` (2 very clear … 10 hazy), without the sun disc. Below the
/// horizon, the grey ground.
pub fn sky_radiance(d: DVec3, sun: DVec3, turbidity: f64) -> DVec3 {
    let t = turbidity.clamp(*TURBIDITY_RANGE.start(), *TURBIDITY_RANGE.end());
    // The model holds for the sun above the horizon; below it, it is held at the horizon.
    let ts = sun.y.clamp(0.0, 1.0).acos().min(PI / 2.0 - 0.01);
    let (xz, yz) = zenith_chromaticity(t, ts);
    let at = |d: DVec3| {
        let theta = d.y.clamp(0.0, 1.0).acos();
        let gamma = d.dot(sun).clamp(-1.0, 1.0).acos();
        let rel = |fit: &Fit| perez(fit, t, theta, gamma) / perez(fit, t, 0.0, ts);
        xyy_to_rgb(xz * rel(&FIT_X), yz * rel(&FIT_YC), rel(&FIT_Y))
    };
    if d.y >= 0.0 {
        at(d)
    } else {
        // A matte ground lit by the sky and the sun: its radiance is albedo × illuminance / π,
        // the illuminance taken as the sky's at the horizon times π plus the sun's.
        let horizon = at(DVec3::new(d.x, 0.0, d.z).normalize_or(DVec3::X));
        let sun_on_ground = SUN_ILLUMINANCE * sun.y.max(0.0) / PI;
        (horizon + DVec3::splat(sun_on_ground)) * GROUND_ALBEDO
    }
}

/// The sun disc's radiance (linear sRGB), warmer as the sun nears the horizon.
pub fn sun_radiance(sun: DVec3) -> DVec3 {
    let half = SUN_HALF_ANGLE_DEG.to_radians();
    let solid_angle = 2.0 * PI * (1.0 - half.cos());
    let warm = DVec3::new(1.0, 0.9, 0.75).lerp(DVec3::new(1.0, 0.98, 0.95), sun.y.clamp(0.0, 1.0));
    warm * (SUN_ILLUMINANCE / solid_angle)
}

/// Sky plus sun disc in unit direction `d`.
pub fn sky(d: DVec3, sun: DVec3, turbidity: f64) -> DVec3 {
    let disc = if d.dot(sun) > SUN_HALF_ANGLE_DEG.to_radians().cos() {
        sun_radiance(sun)
    } else {
        DVec3::ZERO
    };
    sky_radiance(d, sun, turbidity) + disc
}

#[cfg(test)]
mod tests {
    use super::*;

    fn luminance(c: DVec3) -> f64 {
        0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
    }

    #[test]
    fn the_zenith_has_luminance_one_and_the_sky_is_blue() {
        let sun = DVec3::new(0.3, 0.6, -0.74).normalize();
        for t in [2.0, 3.0, 6.0] {
            let z = sky_radiance(DVec3::Y, sun, t);
            assert!((luminance(z) - 1.0).abs() < 0.02, "T {t}: {z}");
            assert!(z.z > z.x, "a clear zenith is blue: {z}");
        }
    }

    /// The model's shape, as the paper's figures show it: brightest around the sun, darkest
    /// some 90° from it, the horizon brighter than the zenith away from the sun, and a hazier
    /// sky less blue.
    #[test]
    fn the_sky_has_the_models_shape() {
        let sun = DVec3::new(0.0, 0.5, -0.866).normalize();
        let t = 3.0;
        let near_sun = luminance(sky_radiance(
            DVec3::new(0.0, 0.45, -0.89).normalize(),
            sun,
            t,
        ));
        let opposite = luminance(sky_radiance(DVec3::new(0.0, 0.5, 0.866), sun, t));
        let zenith = luminance(sky_radiance(DVec3::Y, sun, t));
        let horizon_away = luminance(sky_radiance(DVec3::new(0.0, 0.02, 1.0).normalize(), sun, t));
        assert!(near_sun > 3.0 * zenith, "{near_sun} vs {zenith}");
        assert!(near_sun > opposite, "{near_sun} vs {opposite}");
        assert!(horizon_away > zenith, "{horizon_away} vs {zenith}");
        let blueness = |t: f64| {
            let c = sky_radiance(DVec3::new(0.7, 0.7, 0.0).normalize(), sun, t);
            c.z / c.x
        };
        assert!(
            blueness(2.0) > blueness(8.0),
            "{} {}",
            blueness(2.0),
            blueness(8.0)
        );
    }

    #[test]
    fn the_sun_gives_its_stated_illuminance() {
        let sun = DVec3::new(0.0, 1.0, 0.0);
        // Integrate the disc over its solid angle, facing it.
        let n = 400;
        let half = SUN_HALF_ANGLE_DEG.to_radians();
        let mut e = 0.0;
        for i in 0..n {
            let theta = (i as f64 + 0.5) / n as f64 * half * 1.2;
            let d = DVec3::new(theta.sin(), theta.cos(), 0.0);
            let ring = 2.0 * PI * theta.sin() * (half * 1.2 / n as f64);
            let disc = sky(d, sun, 3.0) - sky_radiance(d, sun, 3.0);
            e += luminance(disc) * theta.cos() * ring;
        }
        let want = SUN_ILLUMINANCE * luminance(DVec3::new(1.0, 0.98, 0.95));
        assert!((e - want).abs() < 0.02 * want, "{e} vs {want}");
    }

    #[test]
    fn everything_is_finite_and_not_negative() {
        for sun in [
            DVec3::Y,
            DVec3::new(1.0, 0.01, 0.0),
            DVec3::new(0.0, -0.3, 0.95),
        ] {
            let sun = sun.normalize();
            for i in 0..200 {
                let (u, v) = ((i % 20) as f64 / 20.0, (i / 20) as f64 / 10.0 + 0.01);
                let d = super::super::environment::uv_to_direction(u, v);
                let c = sky(d, sun, 2.0);
                assert!(c.is_finite() && c.min_element() >= 0.0, "{d} {sun}: {c}");
            }
        }
    }
}
