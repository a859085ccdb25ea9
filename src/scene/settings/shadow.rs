//! The shadow pass's settings: the maps' size, culling and bias, and the lighting pass's filter;
//! and how many lights a loop pass takes, which their maps' memory bounds.

use super::ShadowCull;
use std::fmt;
use std::str::FromStr;

/// Lights per pass of the single-pass mode (`MAX_LIGHTS` of lighting.frag's loop program), as
/// many as their shadow maps' array may hold ([`loop_batch`]). 32 so that a fused
/// frame (one lighting pass) takes up to 32 lights: at 20 it is 0.69-0.91x the two loop passes'
/// frame on the peer scene (docs/performance.md, "Thirty-two lights a pass").
pub const LOOP_LIGHTS: usize = 32;

/// The most bytes the loop's array of 2D shadow maps (`DEPTH_COMPONENT32F`) takes where its
/// lights would need more than [`MIN_BATCH`] layers: sixteen 2048² maps (the viewer look's
/// size), what the array could take before a pass held more than sixteen lights.
const ARRAY_BYTES: u64 = 256 << 20;

/// A loop pass takes at least this many lights, whatever their maps' size (the array of
/// sixteen layers it always had).
const MIN_BATCH: usize = 16;

/// How many lights a loop pass takes with 2D maps of side `size`: [`LOOP_LIGHTS`], fewer
/// (down to [`MIN_BATCH`]) where their array would take more than [`ARRAY_BYTES`].
pub fn loop_batch(size: u32) -> usize {
    let layer = 4 * u64::from(size) * u64::from(size);
    usize::try_from(ARRAY_BYTES / layer.max(1))
        .unwrap_or(LOOP_LIGHTS)
        .clamp(MIN_BATCH, LOOP_LIGHTS)
}

/// How shadow maps are filtered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowFilter {
    /// One hardware comparison, bilinear (2x2 PCF on most drivers): the paper's.
    Hardware,
    /// `taps` hardware comparisons over a Poisson disk of `radius` texels, rotated per pixel.
    Poisson {
        /// Number of taps (1..=32).
        taps: u32,
        /// Disk radius in shadow-map texels.
        radius: f32,
    },
}

impl ShadowFilter {
    /// Taps of the Poisson filter when none are given.
    pub const DEFAULT_TAPS: u32 = 16;
    /// Radius of the Poisson filter when none is given, in texels.
    pub const DEFAULT_RADIUS: f32 = 1.5;

    /// Checks the taps (1..=32) and the radius (> 0, finite).
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            ShadowFilter::Hardware => Ok(()),
            ShadowFilter::Poisson { taps, radius } => {
                if !(1..=32).contains(&taps) {
                    Err(format!("shadow filter taps {taps}: give 1..=32"))
                } else if !(radius > 0.0 && radius.is_finite()) {
                    Err(format!("shadow filter radius {radius}: give a number > 0"))
                } else {
                    Ok(())
                }
            }
        }
    }
}

impl FromStr for ShadowFilter {
    type Err = String;
    /// `hardware`, or `poisson[:TAPS[:RADIUS]]`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("{s:?}: write hardware, or poisson[:TAPS[:RADIUS]] with TAPS in 1..=32, e.g. poisson:16:2")
        };
        let mut parts = s.split(':');
        let filter = match parts.next() {
            Some("hardware") => ShadowFilter::Hardware,
            Some("poisson") => ShadowFilter::Poisson {
                taps: parts
                    .next()
                    .map_or(Ok(Self::DEFAULT_TAPS), |t| t.parse().map_err(|_| bad()))?,
                radius: parts
                    .next()
                    .map_or(Ok(Self::DEFAULT_RADIUS), |r| r.parse().map_err(|_| bad()))?,
            },
            _ => return Err(bad()),
        };
        if parts.next().is_some() || filter.validate().is_err() {
            return Err(bad());
        }
        Ok(filter)
    }
}

impl fmt::Display for ShadowFilter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShadowFilter::Hardware => f.write_str("hardware"),
            ShadowFilter::Poisson { taps, radius } => write!(f, "poisson:{taps}:{radius}"),
        }
    }
}

/// The shadow pass's options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Side of the shadow maps in texels (a light may set its own).
    pub map_size: u32,
    /// Faces culled in the shadow pass.
    pub cull: ShadowCull,
    /// Constant depth bias, in units of the smallest depth step (`glPolygonOffset` units).
    pub bias_constant: f32,
    /// Slope-scaled depth bias (`glPolygonOffset` factor).
    pub bias_slope: f32,
    /// Normal-offset bias, in shadow-map texels: the lit point is moved this many texels (their
    /// world size where it is) along its normal, times the sine of the angle to the light,
    /// before the map is read (Holbert 2011, as Filament and Unreal do). 0: none (the paper's).
    pub bias_normal: f32,
    /// Filtering of the comparison.
    pub filter: ShadowFilter,
}

impl Default for ShadowSettings {
    /// The paper's: front faces culled, no bias, hardware comparison, 512².
    fn default() -> Self {
        ShadowSettings {
            map_size: 512,
            cull: ShadowCull::Front,
            bias_constant: 0.0,
            bias_slope: 0.0,
            bias_normal: 0.0,
            filter: ShadowFilter::Hardware,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thirty-two lights a pass up to maps of 1448² (32 layers under 256 MiB), sixteen at the
    /// viewer look's 2048² and above, never fewer.
    #[test]
    fn a_loop_pass_takes_as_many_lights_as_their_maps_allow() {
        assert_eq!(loop_batch(512), 32);
        assert_eq!(loop_batch(1448), 32);
        assert_eq!(loop_batch(1449), 31);
        assert_eq!(loop_batch(2048), 16);
        assert_eq!(loop_batch(16384), 16);
        assert_eq!(loop_batch(1), 32);
    }
}
