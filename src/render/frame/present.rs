//! The teaching views: each drawn from the frame's buffers, with its caption.

use super::{read_rgba8, Renderer, View};
use crate::error::{Error, Result};
use crate::gl::{Framebuffer, FullscreenTriangle};
use crate::render::inspect::Source;
use crate::render::lighting::{pack_light, LightShadow};
use crate::render::shadow::{plan, ShadowProjection};
use crate::render::shared::EnvPart;
use crate::render::shared::ObjectDraws;
use crate::render::{GpuScene, Inspect, Passes, Show};
use crate::scene::{GBufferLayout, Light};
use glam::{Vec2, Vec3};

/// A teaching view, rendered: the picture and a one-line caption (e.g. the false colour's range).
pub struct Inspected {
    /// The picture, rows top-down.
    pub image: image::RgbaImage,
    /// What it shows.
    pub caption: String,
}

impl Renderer {
    /// Renders one of the teaching views ([`Inspect`]) of `view` and reads it back.
    pub fn inspect(&mut self, scene: &GpuScene, view: &View, what: Inspect) -> Result<Inspected> {
        let (w, h) = (view.settings.width, view.settings.height);
        let (fb, caption, range) = self.present(scene, view, what)?;
        let mut image = read_rgba8(fb, w, h);
        if let Some(range) = range {
            crate::render::legend::label(&mut image, range);
        }
        Ok(Inspected { image, caption })
    }

    /// Renders the teaching view `what` (or the final image) into a framebuffer of the view's
    /// size, for a window to show or a caller to read back. Returns it, a caption, and for the
    /// false-colour view its log10 range.
    pub fn present(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let k = what.light;
        let light = view.lights.get(k).copied().ok_or_else(|| Error::Invalid {
            what: "light",
            message: format!(
                "light {k} does not exist: this view has {} light(s), numbered from 0",
                view.lights.len()
            ),
        });
        let show = what.desc().show;
        // The teaching views show the buffers as they are: supersampling only for the images.
        let mut plain = view.clone();
        if !matches!(show, Show::Final | Show::LightAlone | Show::AmbientAlone) {
            plain.settings.aa = crate::scene::Antialiasing::None;
        }
        let view = &plain;
        let s = &view.settings;
        match show {
            Show::Final => {
                // As `render` draws it: fused and forward where it may be.
                self.draw_keeping_times(scene, view, true)?;
                let caption = format!("final image, {} light(s)", view.lights.len());
                Ok((self.tonemap(s)?, caption, None))
            }
            Show::LightAlone => {
                let mut alone = View {
                    lights: vec![light?],
                    ..view.clone()
                };
                alone.settings.ambient = Vec3::ZERO;
                self.draw_frame(scene, &alone, None, false, false)?;
                let caption = format!("light {k} alone (no ambient), tone-mapped");
                Ok((self.tonemap(s)?, caption, None))
            }
            Show::AmbientAlone => {
                let bare = View {
                    lights: Vec::new(),
                    ..view.clone()
                };
                self.draw_frame(scene, &bare, None, false, false)?;
                let caption =
                    "the ambient term alone (no lights, no environment), tone-mapped".to_string();
                Ok((self.tonemap(s)?, caption, None))
            }
            Show::Environment(part) => self.present_environment(scene, view, what, part),
            Show::Luminance => {
                self.draw(scene, view)?;
                let range = luminance_range(&self.read_luminance(s.width, s.height));
                let caption = format!(
                    "luminance (Rec. 709 Y), log colour scale from {:.3e} (blue) to {:.3e} (red)",
                    10f32.powf(range.x),
                    10f32.powf(range.y)
                );
                let fb = self.draw_view(scene, view, show, |passes| {
                    Ok(Source::Luminance(&passes.lighting.luminance, range))
                })?;
                Ok((fb, caption, Some(range)))
            }
            Show::ShadowMap => self.present_shadow(scene, view, k, light?),
            Show::Term(term) => self.present_term(scene, view, what, light?, term),
            Show::Surface(_) => {
                // The G-buffer and material views read the paper's layout (uv in layer b).
                let mut bare = View {
                    lights: Vec::new(),
                    ..view.clone()
                };
                bare.settings.gbuffer = GBufferLayout::Paper;
                self.draw(scene, &bare)?;
                let caption = format!("{} (G-buffer / materials as sampled)", what.name());
                let fb = self.draw_view(scene, &bare, show, |_| Ok(Source::Surface))?;
                Ok((fb, caption, None))
            }
            Show::Grey(output) | Show::Color(output) => {
                self.present_output(scene, view, what, output)
            }
        }
    }

    /// A view of a pass's output (`Show::Grey`, `Show::Color`): the frame, and for a colour
    /// output the post chain too (whose passes make them), then the output drawn.
    fn present_output(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        output: &'static str,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let show = what.desc().show;
        let s = view.settings.clone();
        self.draw(scene, view)?;
        if matches!(show, Show::Color(_)) {
            self.tonemap(&s)?; // the post chain too: its passes' outputs
        }
        let caption = format!("{}: {}", what.name(), what.desc().about);
        let pass = crate::render::PASSES
            .iter()
            .find(|p| p.views.iter().any(|v| v.name == what.name()))
            .map_or("its pass", |p| p.name);
        let fb = self.draw_view(scene, view, show, |passes| {
            passes
                .output(output)
                .map(|t| match show {
                    Show::Color(_) => Source::Color(t, s.exposure),
                    _ => Source::Grey(t),
                })
                .ok_or_else(|| Error::Invalid {
                    what: "view",
                    message: format!(
                        "the {} view shows a buffer this frame did not make: turn its pass on \
                     (`--{pass}`, or `{pass} = true` under [render])",
                        what.name()
                    ),
                })
        })?;
        Ok((fb, caption, None))
    }

    /// A BRDF term view: the frame's G-buffer, then light k's term over the luminance buffer,
    /// shown as it is (unit-range terms) or in false colour with a legend.
    fn present_term(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        light: Light,
        term: i32,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let s = view.settings.clone();
        self.draw(scene, view)?;
        let passes = &self.passes;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        let packed = pack_light(&light, LightShadow::None, 1, &s.shadow);
        let lighting = &passes.lighting;
        lighting
            .framebuffer()
            .clear(&[crate::gl::Clear::Color(0, [0.0; 4])]);
        lighting.draw_term(&self.programs, &objects, view.camera.eye(), &packed, term)?;
        let about = what
            .desc()
            .about
            .replace("light K", &format!("light {}", what.light));
        if matches!(term, 2 | 3 | 4 | 7) {
            // As it is: linear, no gamma, one byte step = 1/255.
            let mut plain = s;
            plain.tonemap = crate::scene::ToneMapper::Linear;
            plain.exposure = 1.0;
            plain.gamma = crate::scene::Gamma::Power(1.0);
            plain.aa = crate::scene::Antialiasing::None;
            return Ok((self.tonemap(&plain)?, about, None));
        }
        let range = luminance_range(&self.read_luminance(s.width, s.height));
        let caption = format!(
            "{about}: from {:.3e} (blue) to {:.3e} (red)",
            10f32.powf(range.x),
            10f32.powf(range.y)
        );
        let fb = self.draw_view(scene, view, Show::Luminance, |passes| {
            Ok(Source::Luminance(&passes.lighting.luminance, range))
        })?;
        Ok((fb, caption, Some(range)))
    }

    /// An environment view: the frame's G-buffer, then only `part` of the environment's light
    /// in the luminance buffer, tone-mapped.
    fn present_environment(
        &mut self,
        scene: &GpuScene,
        view: &View,
        what: Inspect,
        part: EnvPart,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let Some(env) = &scene.environment else {
            return Err(Error::Invalid {
                what: "view",
                message: format!(
                    "the {} view shows the environment, and this scene has none: add \
                     [environment] to the scene or `--environment studio`",
                    what.name()
                ),
            });
        };
        let bare = View {
            lights: Vec::new(),
            ..view.clone()
        };
        self.draw(scene, &bare)?;
        let passes = &self.passes;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        let target = passes.lighting.framebuffer();
        target.clear(&[crate::gl::Clear::Color(0, [0.0, 0.0, 0.0, 1.0])]);
        let ssao = passes.ssao.result().map(|t| {
            (
                t,
                view.settings
                    .pass::<crate::render::ssao::SsaoSettings>()
                    .radius,
            )
        });
        let eye = view.camera.eye();
        passes
            .environment
            .draw(&self.programs, &objects, target, ssao, env, eye, part)?;
        let caption = format!("{}: {}", what.name(), what.desc().about);
        Ok((self.tonemap(&view.settings)?, caption, None))
    }

    fn present_shadow(
        &mut self,
        scene: &GpuScene,
        view: &View,
        k: usize,
        light: Light,
    ) -> Result<(&Framebuffer, String, Option<Vec2>)> {
        let projection = plan(&light, scene.center, scene.radius);
        let (near, far) = match projection {
            ShadowProjection::Map { near, far, .. } => (near, far),
            ShadowProjection::None => {
                return Err(Error::Invalid {
                    what: "view",
                    message: format!("light {k} casts no shadow (shadow = false)"),
                })
            }
            ShadowProjection::Cube { .. } => {
                return Err(Error::Invalid {
                    what: "view",
                    message: format!(
                        "light {k} uses a cube shadow map; the shadow view shows 2D maps"
                    ),
                })
            }
        };
        let mut bare = View {
            lights: Vec::new(),
            ..view.clone()
        };
        bare.settings.gbuffer = GBufferLayout::Paper;
        self.draw(scene, &bare)?;
        let s = &view.settings;
        let size = light.shadow_map_size.unwrap_or(s.shadow.map_size);
        self.passes
            .shadow
            .draw(&self.programs, scene, &projection, size, &s.shadow)?;
        let caption = format!(
            "shadow map of light {k}: distance from the light, near {near:.2} = white, far {far:.2} = black"
        );
        let near_far = Vec2::new(near, far);
        let fb = self.draw_view(scene, &bare, Show::ShadowMap, |passes| {
            let map = passes.shadow.map_ref(size).expect("drawn above");
            Ok(Source::Shadow(map, near_far))
        })?;
        Ok((fb, caption, None))
    }

    /// Draws a view with the inspect pass, from the source `source` picks among the frame's
    /// passes (drawn already).
    fn draw_view<'a>(
        &'a mut self,
        scene: &GpuScene,
        view: &View,
        show: Show,
        source: impl FnOnce(&'a Passes) -> Result<Source<'a>>,
    ) -> Result<&'a Framebuffer> {
        let passes = &self.passes;
        let source = source(passes)?;
        let objects = object_draws(scene, passes, view, &self.quad, self.scissor);
        self.inspect.draw(&self.programs, show, &objects, source)
    }
}

/// The per-object draws of `view` over the last frame's G-buffer, for a view drawn after it.
pub(super) fn object_draws<'a>(
    scene: &'a GpuScene,
    passes: &'a Passes,
    view: &View,
    quad: &'a FullscreenTriangle,
    scissor: bool,
) -> ObjectDraws<'a> {
    ObjectDraws {
        scene,
        gbuffer: &passes.gbuffer.targets,
        view_projection: view.view_projection(),
        view: view.camera.view(),
        quad,
        scissor,
    }
}

/// The log10 range of the Rec. 709 luminance over the pixels that have any: the 1st and 99th
/// percentiles, so a few extreme pixels do not wash out the scale.
pub fn luminance_range(lum: &image::Rgba32FImage) -> Vec2 {
    let mut logs: Vec<f32> = lum
        .pixels()
        .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2])
        .filter(|y| *y > 0.0 && y.is_finite())
        .map(f32::log10)
        .collect();
    if logs.is_empty() {
        return Vec2::new(-1.0, 0.0);
    }
    logs.sort_by(f32::total_cmp);
    let at = |q: f32| logs[((logs.len() - 1) as f32 * q).round() as usize];
    let (lo, hi) = (at(0.01), at(0.99));
    Vec2::new(lo, if hi > lo { hi } else { lo + 1.0 })
}
