//! The teaching views, as the passes declare them: every intermediate buffer of the frame as a
//! picture (`pbr-gl render --view NAME`, the viewer's number keys and `v`).

use super::PASSES;

/// How a view is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Show {
    /// The tone-mapped frame.
    Final,
    /// The tone-mapped frame of light k alone, without ambient.
    LightAlone,
    /// The tone-mapped frame without any light: the ambient term (and emission) alone.
    AmbientAlone,
    /// The luminance buffer in false colour (log scale), with a legend bar.
    Luminance,
    /// Light k's 2D shadow map as linear depth, near = white.
    ShadowMap,
    /// `inspect.frag` mode N over the G-buffer, drawn per object (its maps bound), in the
    /// paper's G-buffer layout.
    Surface(i32),
    /// One factor of the BRDF for light k (`lighting.frag`'s TERM_VIEW number): the exact value
    /// the lighting shader computes. Unit-range factors (G, F, kD, n·l) shown as they are, 0
    /// black … 1 white; unbounded ones (D and the two lobes) in false colour, log scale.
    Term(i32),
    /// One part of the environment's light alone, tone-mapped (the scene must have an
    /// environment).
    Environment(super::shared::EnvPart),
    /// A pass's one-channel output of that name ([`super::Pass::output`]) in grey, 0 black,
    /// 1 white.
    Grey(&'static str),
    /// A pass's colour output of that name (linear radiance, any size), tone-mapped with the
    /// paper's curve at the frame's exposure, gamma 2.2.
    Color(&'static str),
}

/// A teaching view, as a pass declares it in its [`super::PassInfo`].
#[derive(Debug)]
pub struct ViewDesc {
    /// The name `--view` takes.
    pub name: &'static str,
    /// What it shows, in a few words.
    pub about: &'static str,
    /// How it is made.
    pub show: Show,
}

impl ViewDesc {
    /// Whether the view is of one light (`--light K`).
    pub fn per_light(&self) -> bool {
        matches!(
            self.show,
            Show::LightAlone | Show::ShadowMap | Show::Term(_)
        )
    }
}

/// A view to render: a declared view, and the light k for per-light views.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Inspect {
    name: &'static str,
    /// The light, for per-light views (0 otherwise).
    pub light: usize,
}

impl Inspect {
    /// The final image.
    pub const FINAL: Inspect = Inspect {
        name: "final",
        light: 0,
    };

    /// Every declared view, final first, then the passes' in frame order (the viewer's keys
    /// 1…9, 0 are the first ten).
    pub fn all() -> Vec<Inspect> {
        let mut all = vec![Self::FINAL];
        for v in PASSES.iter().flat_map(|p| p.views) {
            if v.name != Self::FINAL.name {
                all.push(Inspect {
                    name: v.name,
                    light: 0,
                });
            }
        }
        all
    }

    /// Every view's name, as `--view` takes it.
    pub fn names() -> Vec<&'static str> {
        Self::all().iter().map(|v| v.name).collect()
    }

    /// The view called `name` (light 0), if a pass declares it.
    pub fn named(name: &str) -> Option<Self> {
        Self::all().into_iter().find(|v| v.name == name)
    }

    /// The same view of light `k`.
    pub fn of_light(self, k: usize) -> Self {
        Inspect { light: k, ..self }
    }

    /// The view's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Its declaration.
    pub fn desc(&self) -> &'static ViewDesc {
        PASSES
            .iter()
            .flat_map(|p| p.views)
            .find(|v| v.name == self.name)
            .expect("an Inspect is made from a declared view")
    }

    /// A one-line list of the views and what each shows, for help texts.
    pub fn help() -> String {
        Self::all()
            .iter()
            .map(|v| format!("{} ({})", v.name, v.desc().about))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl std::fmt::Display for Inspect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.desc().per_light() {
            write!(f, "{} {}", self.name, self.light)
        } else {
            f.write_str(self.name)
        }
    }
}

/// A view rendered: its file name (`NAME.png`), the picture, the caption.
pub type RenderedView = (String, image::RgbaImage, String);

/// Every view of the frame, rendered into memory: (file name `NAME.png`, picture, caption), in
/// the order of [`Inspect::all`] (per-light views of light 0, false colour with its legend); a
/// view this frame cannot make (`ao` with SSAO off, `shadow` for a cube-map light) is skipped
/// with a log line.
pub fn render_all(
    renderer: &mut super::Renderer,
    scene: &super::GpuScene,
    view: &super::View,
) -> crate::Result<Vec<RenderedView>> {
    let mut out = Vec::new();
    for what in Inspect::all() {
        match renderer.inspect(scene, view, what) {
            Ok(shown) => out.push((format!("{}.png", what.name()), shown.image, shown.caption)),
            Err(e @ crate::Error::Invalid { .. }) => {
                log::info!("{}: skipped ({e})", what.name());
            }
            Err(e) => return Err(e),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_view_is_declared_once_and_final_comes_first() {
        let names = Inspect::names();
        assert_eq!(names[0], "final");
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "{names:?}");
        for n in [
            "position",
            "normal",
            "uv",
            "albedo",
            "shadow",
            "light",
            "luminance",
            "ao",
        ] {
            assert!(Inspect::named(n).is_some(), "{n}");
        }
        assert!(Inspect::named("nope").is_none());
    }
}
