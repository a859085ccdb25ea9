//! The lights of a frame: each light's shadow planned and put in a pass — its own (the
//! paper's) or a loop over several — then drawn: shadow pass, lighting pass, added.

use super::{Clock, View};
use crate::error::Result;
use crate::render::lighting::{
    loop_batch, pack_light, Ambient, GpuLight, LightShadow, LightingPass, ShadowMaps,
};
use crate::render::shadow::{plan, ShadowMap, ShadowPass, ShadowProjection};
use crate::render::shared::ObjectDraws;
use crate::render::{Pass, Programs};
use crate::scene::{Light, LightingMode};
use glam::Vec3;

/// How a frame's lights are drawn: each light with its shadow projection, either in a pass of
/// its own (the paper's) or looped over with others in one pass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightSchedule {
    /// Drawn [`loop_batch`] at a time, their 2D maps in one array.
    pub looped: Vec<(Light, ShadowProjection)>,
    /// Drawn one per pass, each after its own shadow pass.
    pub single: Vec<(Light, ShadowProjection)>,
}

/// Plans every light's shadow for a scene in the sphere (`center`, `radius`) and puts it in a
/// pass: per light in the paper's mode; in the single-pass mode looped, except lights whose
/// shadow needs a cube map, which keep passes of their own.
pub fn schedule(lights: &[Light], mode: LightingMode, center: Vec3, radius: f32) -> LightSchedule {
    let planned = lights.iter().map(|l| (*l, plan(l, center, radius)));
    // Auto: one light is cheaper in the paper's pass (measured 0.72x for the loop on the peer
    // scene at 1024², both runs); from two on, the loop (docs/performance.md).
    let mode = match mode {
        LightingMode::Auto if lights.len() <= 1 => LightingMode::PerLight,
        LightingMode::Auto => LightingMode::SinglePass,
        other => other,
    };
    match mode {
        LightingMode::PerLight => LightSchedule {
            looped: Vec::new(),
            single: planned.collect(),
        },
        LightingMode::SinglePass | LightingMode::Auto => {
            let (looped, single) =
                planned.partition(|(_, p)| !matches!(p, ShadowProjection::Cube { .. }));
            LightSchedule { looped, single }
        }
    }
}

/// Where the lights go: added into the luminance buffer, or, in a fused frame (one lighting
/// pass), with the ambient term and the environment's light (darkened by the SSAO result, if
/// any) tone-mapped into the 8-bit target.
pub(super) enum Into<'a> {
    Luminance,
    Fused(Ambient<'a>),
    /// The fused frame from the objects' own triangles (no G-buffer, no SSAO).
    Forward(Ambient<'a>),
}

/// The side of the looped lights' shadow-map array: the largest any of them asks for.
pub(super) fn array_size(looped: &[(Light, ShadowProjection)], default: u32) -> u32 {
    looped
        .iter()
        .map(|(l, _)| l.shadow_map_size.unwrap_or(default))
        .max()
        .unwrap_or(default)
}

/// Per light: its shadow pass, then its lighting pass (added); in the single-pass mode, the
/// shadow maps of up to [`loop_batch`] lights, then one lighting pass for all of them.
pub(super) fn draw_lights(
    programs: &Programs,
    shadow: &mut ShadowPass,
    lighting: &LightingPass,
    objects: &ObjectDraws,
    view: &View,
    clock: &mut Clock,
    into: Into,
) -> Result<()> {
    let s = &view.settings;
    let scene = objects.scene;
    let eye = view.camera.eye();
    let plan = schedule(&view.lights, s.lighting, scene.center, scene.radius);
    let pass = Lit {
        programs,
        lighting,
        objects,
        eye,
        settings: s,
        into: &into,
    };
    if plan.looped.is_empty() && plan.single.is_empty() && !matches!(into, Into::Luminance) {
        // No light: the fused frame still draws the ambient term.
        pass.draw(&[], ShadowMaps::default())?;
        clock.lap(<LightingPass as Pass>::INFO.name);
    }
    if !plan.looped.is_empty() {
        // One map size for the whole array: the largest any of these lights asks for.
        let size = array_size(&plan.looped, s.shadow.map_size);
        let per_pass = loop_batch(size);
        let layers = plan
            .looped
            .iter()
            .filter(|(_, p)| matches!(p, ShadowProjection::Map { .. }))
            .count();
        shadow.array(size, layers.min(per_pass) as u32)?;
        for batch in plan.looped.chunks(per_pass) {
            let mut packed = Vec::with_capacity(batch.len());
            let mut layer = 0;
            for (light, projection) in batch {
                let sh = match *projection {
                    ShadowProjection::Map {
                        view_projection, ..
                    } => {
                        shadow.draw_layer(programs, scene, projection, layer, &s.shadow)?;
                        layer += 1;
                        LightShadow::Layer {
                            layer: layer as u32 - 1,
                            view_projection,
                        }
                    }
                    _ => LightShadow::None,
                };
                packed.push(pack_light(light, sh, size, &s.shadow));
            }
            clock.lap(<ShadowPass as Pass>::INFO.name);
            let maps = ShadowMaps {
                array: shadow.array_ref(),
                cube: None,
            };
            pass.draw(&packed, maps)?;
            clock.lap(<LightingPass as Pass>::INFO.name);
        }
    }
    for (light, projection) in &plan.single {
        let size = light.shadow_map_size.unwrap_or(s.shadow.map_size);
        let map = shadow.draw(programs, scene, projection, size, &s.shadow)?;
        clock.lap(<ShadowPass as Pass>::INFO.name);
        let (sh, maps) = match (map, *projection) {
            (
                ShadowMap::Layer(t, layer),
                ShadowProjection::Map {
                    view_projection, ..
                },
            ) => (
                LightShadow::Layer {
                    layer,
                    view_projection,
                },
                ShadowMaps {
                    array: Some(t),
                    cube: None,
                },
            ),
            (ShadowMap::Cube(t), ShadowProjection::Cube { far, .. }) => (
                LightShadow::Cube { far },
                ShadowMaps {
                    array: None,
                    cube: Some(t),
                },
            ),
            _ => (LightShadow::None, ShadowMaps::default()),
        };
        let packed = [pack_light(light, sh, size, &s.shadow)];
        pass.draw(&packed, maps)?;
        clock.lap(<LightingPass as Pass>::INFO.name);
    }
    Ok(())
}

/// One lighting pass's inputs but its lights and maps.
struct Lit<'a> {
    programs: &'a Programs,
    lighting: &'a LightingPass,
    objects: &'a ObjectDraws<'a>,
    eye: Vec3,
    settings: &'a crate::scene::RenderSettings,
    into: &'a Into<'a>,
}

impl Lit<'_> {
    /// Draws `packed`: with the one-light program for one light or none (with its cube map
    /// where it has one), else with the loop's.
    fn draw(&self, packed: &[GpuLight], maps: ShadowMaps) -> Result<()> {
        let (p, o, eye, s) = (self.programs, self.objects, self.eye, self.settings);
        match self.into {
            Into::Luminance => self.lighting.draw(p, o, eye, packed, maps, s),
            Into::Fused(ambient) => self
                .lighting
                .draw_fused(p, o, eye, packed, maps, s, ambient),
            Into::Forward(ambient) => self
                .lighting
                .draw_forward(p, o, eye, packed, maps, s, ambient),
        }
    }
}
