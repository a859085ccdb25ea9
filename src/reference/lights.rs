//! The CPU mirror of `shaders/lights.glsl` and of the lighting pass's sum: a light's
//! direction, falloff and spot cone, and the radiance a surface point sends towards the eye
//! from it (unshadowed), through [`super::brdf`].

use super::brdf::surface_shading;
use glam::DVec3;

/// As `MIN_DISTANCE2` in lights.glsl: a punctual light occupies 1 cm.
pub const MIN_DISTANCE2: f64 = 1e-4;

/// The unit direction from `p` towards `light`, and the squared distance the inverse square
/// uses (at least [`MIN_DISTANCE2`]); a zero direction when the light is at `p`.
pub fn towards(p: DVec3, light: DVec3) -> (DVec3, f64) {
    let to_light = light - p;
    let d2 = to_light.length_squared();
    let l = if d2 > 0.0 {
        to_light / d2.sqrt()
    } else {
        DVec3::ZERO
    };
    (l, d2.max(MIN_DISTANCE2))
}

/// A surface point as the lighting pass sees it: position, normal and the three material values.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    /// World position.
    pub p: DVec3,
    /// Normal (normalised here).
    pub n: DVec3,
    /// Linear albedo.
    pub albedo: DVec3,
    /// Metalness, 0..=1.
    pub metalness: f64,
    /// Roughness, 0..=1.
    pub roughness: f64,
}

/// Radiance leaving `s` towards `eye` from one point light (the lighting pass, unshadowed):
/// `surface_shading · light_color / distance²`, where `light_color` is colour × intensity.
pub fn point_light(s: &Surface, eye: DVec3, light_position: DVec3, light_color: DVec3) -> DVec3 {
    let v = (eye - s.p).normalize();
    let (l, d2) = towards(s.p, light_position);
    surface_shading(s.n.normalize(), v, l, s.albedo, s.metalness, s.roughness) * light_color / d2
}

/// GLSL's `smoothstep`.
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Radiance leaving `s` towards `eye` from any light (unshadowed), as `lighting.frag`:
/// point and spot fall off with the inverse square of the distance, a spot also with
/// `smoothstep(cos outer, cos inner, cos angle)`; a directional light has no falloff.
pub fn shade(s: &Surface, eye: DVec3, light: &crate::scene::Light) -> DVec3 {
    use crate::scene::LightKind;
    let color = (light.color * light.intensity).as_dvec3();
    let v = (eye - s.p).normalize();
    let n = s.n.normalize();
    let (l, radiance) = match light.kind {
        LightKind::Directional { direction } => (-direction.as_dvec3().normalize(), color),
        kind => {
            let (l, d2) = towards(s.p, light.position.as_dvec3());
            let mut radiance = color / d2;
            if let Some(range) = light.range {
                let r = d2 / (range as f64 * range as f64);
                radiance *= (1.0 - r * r).clamp(0.0, 1.0).powi(2);
            }
            if let LightKind::Spot {
                direction,
                inner_deg,
                outer_deg,
            } = kind
            {
                let cos = (-l).dot(direction.as_dvec3().normalize());
                let (outer, inner) = (
                    (outer_deg as f64).to_radians().cos(),
                    (inner_deg as f64).to_radians().cos(),
                );
                radiance *= match light.spot_ramp {
                    crate::scene::SpotRamp::Smoothstep => smoothstep(outer, inner, cos),
                    crate::scene::SpotRamp::Squared => {
                        ((cos - outer) / (inner - outer)).clamp(0.0, 1.0).powi(2)
                    }
                };
            }
            (l, radiance)
        }
    };
    surface_shading(n, v, l, s.albedo, s.metalness, s.roughness) * radiance
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_light_at_the_eye_or_on_the_surface_gives_finite_shading() {
        let n = DVec3::new(0.0, 1.0, 0.0);
        // V = L: dot(V, H) rounds to just over 1 for many directions.
        for i in 0..1000 {
            let a = i as f64 * 0.0123;
            let v = DVec3::new(a.cos(), 0.3 + (a * 1.7).sin().abs(), a.sin()).normalize();
            let c = surface_shading(n, v, v, DVec3::splat(0.9), 0.5, 0.4);
            assert!(c.is_finite(), "{v}: {c}");
        }
        // Light exactly behind the surface from the eye (V + L = 0), and at the point itself.
        let v = DVec3::new(0.6, 0.8, 0.0);
        assert!(surface_shading(n, v, -v, DVec3::ONE, 0.0, 0.5).is_finite());
        let s = Surface {
            p: DVec3::ZERO,
            n,
            albedo: DVec3::ONE,
            metalness: 0.0,
            roughness: 0.5,
        };
        assert!(point_light(&s, DVec3::new(0.0, 2.0, 0.0), DVec3::ZERO, DVec3::ONE).is_finite());
        // Closer than 1 cm the inverse square stops growing.
        let near = point_light(
            &s,
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.0, 1e-3, 0.0),
            DVec3::ONE,
        );
        let cm = point_light(
            &s,
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.0, 1e-2, 0.0),
            DVec3::ONE,
        );
        assert!((near - cm).length() < 1e-9 * cm.length(), "{near} {cm}");
    }
}
