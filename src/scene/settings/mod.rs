//! The render settings, and the one vocabulary for their words: every enum here parses from
//! and prints as the word the scene file and the command line both use (`FromStr` /
//! `Display`), and [`RenderSettings::validate`] holds every range in one place.

pub mod declared;
mod values;

use super::hex_color;
use crate::error::{Error, Result};
use glam::Vec3;
use std::fmt;
use std::str::FromStr;

/// The largest image or shadow-map side accepted, in pixels.
pub const MAX_SIZE: u32 = 16384;

/// Checks a size in pixels: 1..=[`MAX_SIZE`].
pub(crate) fn check_size(what: &'static str, v: u32) -> Result<()> {
    if (1..=MAX_SIZE).contains(&v) {
        Ok(())
    } else {
        Err(Error::Invalid {
            what,
            message: format!("{v}: give a whole number of pixels in 1..={MAX_SIZE}"),
        })
    }
}

/// Writes `words` as "a, b or c" for error messages.
fn one_of(words: &[&str]) -> String {
    match words {
        [] => String::new(),
        [one] => format!("\"{one}\""),
        [rest @ .., last] => format!(
            "{} or \"{last}\"",
            rest.iter()
                .map(|w| format!("\"{w}\""))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `FromStr` and `Display` for a plain enum of words.
macro_rules! words {
    ($ty:ident, $what:literal, { $($variant:ident => $word:literal),* $(,)? }) => {
        impl $ty {
            /// Every word, in order.
            pub const WORDS: &'static [&'static str] = &[$($word),*];
        }
        impl FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($word => Ok($ty::$variant),)*
                    _ => Err(format!(
                        "unknown {} {s:?}: use {}",
                        $what,
                        one_of(Self::WORDS)
                    )),
                }
            }
        }
        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(match self { $($ty::$variant => $word,)* })
            }
        }
    };
}

mod look;
mod owned;
mod shadow;
pub use look::Look;
pub use owned::{OwnedSettings, PassSettings};
pub use shadow::{loop_batch, ShadowFilter, ShadowSettings, LOOP_LIGHTS};

/// How the final pass encodes tone-mapped values for 8-bit output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gamma {
    /// `pow(c, 1/gamma)`, as the paper's program did.
    Power(f32),
    /// The exact sRGB transfer curve, applied by an sRGB render target (`GL_FRAMEBUFFER_SRGB`).
    Srgb,
}

impl FromStr for Gamma {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("srgb") {
            return Ok(Gamma::Srgb);
        }
        match s.parse::<f32>() {
            Ok(g) if g > 0.0 && g.is_finite() => Ok(Gamma::Power(g)),
            _ => Err(format!(
                "{s:?} is not a gamma: give a number > 0 such as 2.2, or \"srgb\""
            )),
        }
    }
}

impl fmt::Display for Gamma {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Gamma::Power(g) => write!(f, "{g}"),
            Gamma::Srgb => f.write_str("srgb"),
        }
    }
}

/// Which faces the shadow pass culls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowCull {
    /// Front faces: the map holds back faces, lit surfaces never meet themselves (the paper's).
    Front,
    /// Back faces: the map holds the lit surfaces themselves (acne unless biased).
    Back,
    /// None: both (open meshes cast shadows; needs a bias).
    None,
    /// As the G-buffer pass culls them: a single-sided object's back faces (a ray from behind
    /// passes through it, as the camera's do), none of a double-sided one's. Needs a bias;
    /// the viewer look's.
    Material,
}

words!(ShadowCull, "shadow cull", {
    Front => "front", Back => "back", None => "none", Material => "material"
});

/// How the lights' contributions are computed. Every mode gives the same luminance within
/// float error (`tests/lights.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightingMode {
    /// The fastest mode, as measured (docs/performance.md): the paper's per-light pass for one
    /// light (the loop measured 0.72x there on the peer scene), the single-pass loop from two
    /// lights on (up to 1.9x faster from five). The default.
    Auto,
    /// The paper's: per light a shadow pass and a lighting pass, added into the luminance buffer.
    PerLight,
    /// All the 2D shadow maps of up to 32 lights (16 with maps over 1448²) in one texture
    /// array, then one lighting pass that loops over them, reading the G-buffer and the
    /// materials once. Cube-map lights still get their own passes.
    SinglePass,
}

words!(LightingMode, "lighting", {
    Auto => "auto", PerLight => "per-light", SinglePass => "single-pass"
});

/// The tone-mapping operator of the final pass, applied to `L · exposure` (CPU mirror:
/// `crate::reference::tonemap`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToneMapper {
    /// The paper's: `1 − exp(−x)`.
    #[default]
    Paper,
    /// Reinhard et al. 2002, extended (their eq. 4), per channel: `x (1 + x / w²) / (1 + x)`,
    /// `w` the white point (`white_point`), which maps to 1.
    Reinhard,
    /// The ACES filmic curve as fitted by Narkowicz (2015):
    /// `x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)`, clamped.
    Aces,
    /// Khronos PBR Neutral (2024): colours below 0.76 pass (less a 0.04 offset), highlights are
    /// compressed and desaturated.
    PbrNeutral,
    /// AgX (Troy Sobotka), in Benjamin Wrensch's minimal form (2024): inset matrix, log2
    /// encoding over [−12.47, 4.03] EV, the sigmoid's polynomial fit, outset, 2.2 power.
    Agx,
    /// Clamp to 0..1.
    Linear,
}

words!(ToneMapper, "tone mapper", {
    Paper => "paper", Reinhard => "reinhard", Aces => "aces", PbrNeutral => "pbr-neutral",
    Agx => "agx", Linear => "linear"
});

/// The shading model of the lighting pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Shading {
    /// The paper's Cook-Torrance, metalness workflow.
    #[default]
    Pbr,
    /// Normalised Blinn-Phong with parameters converted from the metalness-workflow material
    /// (`brdf::phong_shading`): the model the paper argues against, for the comparison.
    Phong,
}

words!(Shading, "shading", { Pbr => "pbr", Phong => "phong" });

/// Antialiasing of the final image (beyond the paper; default none).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Antialiasing {
    /// None: the paper's frame.
    #[default]
    None,
    /// FXAA (Lottes' FXAA 3.11, quality preset 12's search, on the tone-mapped image).
    Fxaa,
    /// Supersampling: every pass at 2 × 2 the pixels, tone-mapped, then averaged.
    Ssaa2,
    /// Supersampling at 4 × 4.
    Ssaa4,
    /// Supersampling at 8 × 8 (a reference for the others).
    Ssaa8,
    /// Four samples a pixel: multisampled (each pixel shaded once, its four samples covered
    /// and depth-tested apart) in a frame drawn forward — one light or none, `lighting =
    /// "auto"`, no SSAO, nothing reading the luminance — and supersampled 2 × 2 (each sample
    /// shaded) in any other.
    Msaa4,
}

words!(Antialiasing, "antialiasing", {
    None => "none", Fxaa => "fxaa", Ssaa2 => "ssaa2", Ssaa4 => "ssaa4", Ssaa8 => "ssaa8",
    Msaa4 => "msaa4"
});

impl Antialiasing {
    /// The supersampling factor per axis (1 without supersampling); `msaa4`'s where its frame
    /// is not drawn forward (2).
    pub fn factor(self) -> u32 {
        match self {
            Antialiasing::Ssaa2 | Antialiasing::Msaa4 => 2,
            Antialiasing::Ssaa4 => 4,
            Antialiasing::Ssaa8 => 8,
            Antialiasing::None | Antialiasing::Fxaa => 1,
        }
    }

    /// The samples a pixel of a frame drawn forward is multisampled with (1: none).
    pub fn multisamples(self) -> u32 {
        match self {
            Antialiasing::Msaa4 => 4,
            _ => 1,
        }
    }
}

/// What the G-buffer holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GBufferLayout {
    /// The paper's two layers: position + normal.x, normal.yz + uv; every fullscreen pass
    /// samples each object's maps again.
    Paper,
    /// A third layer into which the G-buffer pass samples the maps once (albedo + occlusion;
    /// roughness and metalness replace the uv in layer b).
    MaterialLayer,
}

words!(GBufferLayout, "gbuffer", { Paper => "paper", MaterialLayer => "material-layer" });

/// Image size and every pass's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// The multiplier of the luminance before tone mapping (`2^exposure_ev` in scene files).
    pub exposure: f32,
    /// The tone-mapping operator (default the paper's, `1 − exp(−L · exposure)`).
    pub tonemap: ToneMapper,
    /// Reinhard's white point: the exposed value that maps to 1.
    pub white_point: f32,
    /// Antialiasing of the final image.
    pub aa: Antialiasing,
    /// The lighting pass's shading model (the paper's PBR by default).
    pub shading: Shading,
    /// Output encoding.
    pub gamma: Gamma,
    /// Ambient light (linear RGB): adds `ambient · albedo` to every covered pixel; the background.
    pub ambient: Vec3,
    /// Shadow maps: size, culling, bias, filter.
    pub shadow: ShadowSettings,
    /// Per-light passes (the paper's) or the single-pass loop.
    pub lighting: LightingMode,
    /// The paper's two G-buffer layers, or the material layer.
    pub gbuffer: GBufferLayout,
    /// The settings passes declare in their own files ([`PassSettings`]): read them with
    /// [`RenderSettings::pass`], change them with [`RenderSettings::pass_mut`].
    pub owned: OwnedSettings,
}

impl Default for RenderSettings {
    /// The original program's defaults.
    fn default() -> Self {
        RenderSettings {
            width: 1024,
            height: 1024,
            exposure: 0.1,
            tonemap: ToneMapper::Paper,
            white_point: 4.0,
            aa: Antialiasing::None,
            shading: Shading::Pbr,
            gamma: Gamma::Power(2.2),
            ambient: hex_color("4d479b").expect("valid hex"),
            shadow: ShadowSettings::default(),
            lighting: LightingMode::Auto,
            gbuffer: GBufferLayout::Paper,
            owned: OwnedSettings::default(),
        }
    }
}

impl RenderSettings {
    /// Checks every range: sizes, exposure, gamma, ambient, shadow bias and filter, SSAO.
    pub fn validate(&self) -> Result<()> {
        let invalid = |what, message: String| Err(Error::Invalid { what, message });
        check_size("width", self.width)?;
        check_size("height", self.height)?;
        check_size("shadow map size", self.shadow.map_size)?;
        if !(self.exposure > 0.0 && self.exposure.is_finite()) {
            return invalid("exposure", format!("{}: give a number > 0", self.exposure));
        }
        let k = self.aa.factor();
        if self.width * k > MAX_SIZE || self.height * k > MAX_SIZE {
            return invalid(
                "antialiasing",
                format!(
                    "{}: {}x{} supersampled is {}x{}, over {MAX_SIZE}: use a smaller factor or size",
                    self.aa,
                    self.width,
                    self.height,
                    self.width * k,
                    self.height * k
                ),
            );
        }
        if !(self.white_point > 0.0 && self.white_point.is_finite()) {
            return invalid(
                "white point",
                format!("{}: give a number > 0", self.white_point),
            );
        }
        if let Gamma::Power(g) = self.gamma {
            if !(g > 0.0 && g.is_finite()) {
                return invalid("gamma", format!("{g}: give a number > 0, or srgb"));
            }
        }
        if !self.ambient.is_finite() || self.ambient.min_element() < 0.0 {
            return invalid(
                "ambient",
                format!("{}: give finite values ≥ 0", self.ambient),
            );
        }
        let s = &self.shadow;
        if !s.bias_constant.is_finite() || !s.bias_slope.is_finite() {
            return invalid(
                "shadow bias",
                format!("{}, {}: give finite numbers", s.bias_constant, s.bias_slope),
            );
        }
        if !(0.0..=64.0).contains(&s.bias_normal) {
            return invalid(
                "shadow bias",
                format!("normal offset {}: give 0..=64 texels", s.bias_normal),
            );
        }
        s.filter
            .validate()
            .or_else(|m| invalid("shadow filter", m))?;
        self.owned
            .validate()
            .or_else(|(what, message)| invalid(what, message))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_word_parses_back_from_what_it_prints() {
        for w in ShadowCull::WORDS {
            assert_eq!(w.parse::<ShadowCull>().unwrap().to_string(), *w);
        }
        for w in LightingMode::WORDS {
            assert_eq!(w.parse::<LightingMode>().unwrap().to_string(), *w);
        }
        for w in GBufferLayout::WORDS {
            assert_eq!(w.parse::<GBufferLayout>().unwrap().to_string(), *w);
        }
        for w in Look::WORDS {
            assert_eq!(w.parse::<Look>().unwrap().to_string(), *w);
        }
        for f in ["hardware", "poisson:16:1.5", "poisson:4:2"] {
            assert_eq!(f.parse::<ShadowFilter>().unwrap().to_string(), f);
        }
        assert_eq!(
            "poisson".parse::<ShadowFilter>(),
            Ok(ShadowFilter::Poisson {
                taps: 16,
                radius: 1.5
            })
        );
        for bad in [
            "poisson:0",
            "poisson:33",
            "poisson:4:-1",
            "poisson:4:1:2",
            "hard",
        ] {
            assert!(bad.parse::<ShadowFilter>().is_err(), "{bad}");
        }
        assert_eq!("srgb".parse::<Gamma>(), Ok(Gamma::Srgb));
        assert_eq!("2.2".parse::<Gamma>().unwrap().to_string(), "2.2");
        let e = "sideways".parse::<ShadowCull>().unwrap_err();
        assert!(
            e.contains("\"front\", \"back\", \"none\" or \"material\""),
            "{e}"
        );
    }

    #[test]
    fn validate_names_the_setting() {
        assert!(RenderSettings::default().validate().is_ok());
        let s = RenderSettings {
            width: 0,
            ..Default::default()
        };
        assert!(s.validate().unwrap_err().to_string().contains("width"));
        let mut s = RenderSettings::default();
        s.shadow.bias_slope = f32::NAN;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("shadow bias"));
    }
}
