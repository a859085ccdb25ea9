//! The lights: point, spot and directional, each checked, and the original's orbiting rig.

use super::{direction, hex_color};
use crate::error::Result;
use glam::Vec3;

/// What kind of light, and its kind's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Light from a point in all directions: radiance `color · intensity / d²` (pure inverse
    /// square, as the paper's program did).
    Point,
    /// A point light restricted to a cone around `direction`: full inside `inner_deg` (half
    /// angle), none outside `outer_deg`, a smooth (smoothstep of the cosine) falloff between.
    Spot {
        /// Unit axis of the cone.
        direction: Vec3,
        /// Half angle of the full-intensity cone, degrees.
        inner_deg: f32,
        /// Half angle beyond which nothing arrives, degrees.
        outer_deg: f32,
    },
    /// Parallel light travelling along `direction`: irradiance `color · intensity`, no falloff.
    Directional {
        /// Unit direction the light travels in (from the light towards the scene).
        direction: Vec3,
    },
}

/// A light. `position` is unused by directional lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Point, spot or directional, with the kind's parameters.
    pub kind: LightKind,
    /// Position (point and spot).
    pub position: Vec3,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Intensity multiplier (directional: irradiance multiplier).
    pub intensity: f32,
    /// Whether the light casts shadows.
    pub shadow: bool,
    /// This light's shadow map size; `None`: `[render] shadow_map_size`.
    pub shadow_map_size: Option<u32>,
    /// Point and spot: beyond this distance no light arrives, with glTF's smooth window
    /// `clamp(1 − (d/range)⁴, 0, 1)²` on the inverse square (KHR_lights_punctual). `None`:
    /// the pure inverse square, unbounded (the paper's).
    pub range: Option<f32>,
    /// How a spot light fades between its inner and outer cone.
    pub spot_ramp: SpotRamp,
}

/// A spot light's fade from the inner to the outer cone, in `t = (cos θ − cos outer) /
/// (cos inner − cos outer)` clamped to 0..1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SpotRamp {
    /// `smoothstep`: 3t² − 2t³ (pbr-gl's scene files).
    #[default]
    Smoothstep,
    /// t², KHR_lights_punctual's recommended falloff (glTF files).
    Squared,
}

impl Light {
    /// A shadow-casting point light.
    pub fn point(position: Vec3, color: Vec3, intensity: f32) -> Self {
        Light {
            kind: LightKind::Point,
            position,
            color,
            intensity,
            shadow: true,
            shadow_map_size: None,
            range: None,
            spot_ramp: SpotRamp::Smoothstep,
        }
    }

    /// Checks the light's numbers: finite position and colour, colour and intensity ≥ 0, a
    /// finite unit direction, a spot's 0 ≤ inner ≤ outer < 89, a shadow map size in range.
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| {
            Err(crate::Error::Invalid {
                what: "light",
                message,
            })
        };
        if !self.position.is_finite() || !self.color.is_finite() || self.color.min_element() < 0.0 {
            return bad(format!(
                "position {} / color {}: give finite values, colour ≥ 0",
                self.position, self.color
            ));
        }
        if !(self.intensity >= 0.0 && self.intensity.is_finite()) {
            return bad(format!(
                "intensity {}: give a finite number ≥ 0",
                self.intensity
            ));
        }
        let direction = match self.kind {
            LightKind::Point => None,
            LightKind::Spot {
                direction,
                inner_deg,
                outer_deg,
            } => {
                if !(0.0 < outer_deg
                    && outer_deg < 89.0
                    && 0.0 <= inner_deg
                    && inner_deg <= outer_deg)
                {
                    return bad(format!("spot inner {inner_deg} / outer {outer_deg}: give 0 ≤ inner ≤ outer, 0 < outer < 89 degrees"));
                }
                Some(direction)
            }
            LightKind::Directional { direction } => Some(direction),
        };
        if let Some(d) = direction {
            if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
                return bad(format!("direction {d}: give a finite unit vector"));
            }
        }
        if let Some(n) = self.shadow_map_size {
            super::settings::check_size("light shadow map size", n)?;
        }
        if let Some(r) = self.range {
            if !(r > 0.0 && r.is_finite()) {
                return bad(format!("range {r}: give a finite distance > 0"));
            }
        }
        Ok(())
    }

    /// A shadow-casting spot light at `position` pointing along `direction`.
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        inner_deg: f32,
        outer_deg: f32,
        color: Vec3,
        intensity: f32,
    ) -> Self {
        Light {
            kind: LightKind::Spot {
                direction: direction.normalize_or(Vec3::NEG_Y),
                inner_deg,
                outer_deg,
            },
            ..Self::point(position, color, intensity)
        }
    }

    /// A shadow-casting directional light travelling along `direction`.
    pub fn directional(direction: Vec3, color: Vec3, intensity: f32) -> Self {
        Light {
            kind: LightKind::Directional {
                direction: direction.normalize_or(Vec3::NEG_Y),
            },
            ..Self::point(Vec3::ZERO, color, intensity)
        }
    }
}

/// The original program's rig: `count` lights on a sphere of `radius` around `center`, evenly
/// spaced in azimuth, θᵢ = 360°·i/count + 30°·t, φᵢ = elevation + swing·sin(θᵢ + 13°·t)
/// (t in seconds; the original had elevation 0 and swing 45°), sharing `intensity` equally.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitRig {
    /// Number of lights.
    pub count: u32,
    /// Sphere radius.
    pub radius: f32,
    /// Sphere centre.
    pub center: Vec3,
    /// Linear RGB colour of every light.
    pub color: Vec3,
    /// Total intensity, split equally over the lights.
    pub intensity: f32,
    /// Mean elevation φ in degrees.
    pub elevation_deg: f32,
    /// Amplitude of φ's swing in degrees.
    pub swing_deg: f32,
}

impl Default for OrbitRig {
    /// The original program's defaults: 5 lights, radius 7, `e0bd91`, 250 in all.
    fn default() -> Self {
        OrbitRig {
            count: 5,
            radius: 7.0,
            center: Vec3::ZERO,
            color: hex_color("e0bd91").expect("valid hex"),
            intensity: 250.0,
            elevation_deg: 0.0,
            swing_deg: 45.0,
        }
    }
}

impl OrbitRig {
    /// The rig's lights at time `t` seconds.
    pub fn lights(&self, t: f32) -> Vec<Light> {
        (0..self.count)
            .map(|i| {
                let theta = 360.0 * i as f32 / self.count as f32 + 30.0 * t;
                let phi =
                    self.elevation_deg + self.swing_deg * (theta + 13.0 * t).to_radians().sin();
                Light::point(
                    self.center + self.radius * direction(theta, phi),
                    self.color,
                    self.intensity / self.count as f32,
                )
            })
            .collect()
    }
}
