//! The looks a scene's settings start from: the paper's frame, or what glTF viewers show.

use super::{
    one_of, Antialiasing, Gamma, RenderSettings, ShadowCull, ShadowFilter, ShadowSettings,
    ToneMapper,
};
use glam::Vec3;
use std::fmt;
use std::str::FromStr;

/// The defaults a scene starts from: the paper's frame, or what glTF viewers show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Look {
    /// The paper's (and its program's) frame: exposure 0.1, its tone map, gamma 2.2, the
    /// purple ambient, shadows with front faces culled and no bias. Scene files get it unless
    /// they hold only glTF objects and set no light and no environment.
    #[default]
    Paper,
    /// What the Khronos Sample Viewer, three.js and model-viewer show a glTF model with:
    /// the neutral `room` environment (blurred as the background), Khronos PBR Neutral at
    /// EV 0, the sRGB curve, 4 x multisampling (2 x 2 supersampling where the frame is not
    /// drawn forward), shadows biased for open and thin geometry,
    /// and a front view from a little above. A glTF file alone gets it.
    Viewer,
}

words!(Look, "look", { Paper => "paper", Viewer => "viewer" });

impl Look {
    /// The render settings this look starts from (the paper's: [`RenderSettings::default`]).
    pub fn settings(self) -> RenderSettings {
        match self {
            Look::Paper => RenderSettings::default(),
            Look::Viewer => RenderSettings {
                exposure: 1.0,
                tonemap: ToneMapper::PbrNeutral,
                gamma: Gamma::Srgb,
                // Measured on the Khronos models against SSAA8 (docs/frame.md): FXAA no better
                // than none by FLIP (it blurs their texture detail), SSAA2 and MSAA4 half the
                // error; MSAA4 shades once a pixel where the frame is drawn forward (a glTF
                // file's, with its lights: none or one), SSAA2 four times.
                aa: Antialiasing::Msaa4,
                ambient: Vec3::ZERO,
                shadow: ShadowSettings {
                    map_size: 2048,
                    cull: ShadowCull::Material,
                    bias_constant: 1.0,
                    bias_slope: 1.5,
                    bias_normal: 1.5,
                    filter: ShadowFilter::Hardware,
                },
                ..RenderSettings::default()
            },
        }
    }

    /// The orbit angles (azimuth θ from +X towards +Z, elevation φ, degrees) a camera left
    /// open by the scene starts from: the paper's three-quarter view, or the front (+Z, where
    /// glTF models face) from 15° above.
    pub fn orbit(self) -> (f32, f32) {
        match self {
            Look::Paper => (45.0, 35.264),
            Look::Viewer => (90.0, 15.0),
        }
    }
}
