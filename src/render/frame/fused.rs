//! The fused and forward frames (docs/frame.md, "Beyond the paper's frame"): when a frame may
//! be drawn as one draw of ambient + environment + lights + tone map + gamma, when that draw
//! may be made from the objects' own triangles, and the draw itself.

use super::lights::{self, draw_lights, Into};
use super::{Clock, View};
use crate::error::Result;
use crate::gl;
use crate::render::environment::EnvironmentPass;
use crate::render::lighting::{loop_batch, Ambient, LightingPass};
use crate::render::shadow::ShadowPass;
use crate::render::shared::{Holds, ObjectDraws, Post};
use crate::render::tonemap::TonemapPass;
use crate::render::{GpuScene, Pass};
use crate::scene::Gamma;

/// A fused frame of at most this many lights is drawn forward
/// ([`crate::Renderer::set_forward`]): one or two lights (or none), where it wins on llvmpipe
/// (1.08–1.16× the fused frame at one light on the peer scene; at two, interleaved with
/// three-d, ~1.1× at 512² and 1024²); at three it wins at 1024² and loses at 512², at five it
/// loses (docs/performance.md, "The forward frame").
pub const FORWARD_LIGHTS: usize = 2;

/// Whether the frame can be fused: nothing between the lights and the tone map reads or
/// adds to the luminance, and the lights are one lighting pass.
pub(super) fn fusable(scene: &GpuScene, view: &View, floor: bool) -> bool {
    let s = &view.settings;
    let plan = lights::schedule(&view.lights, s.lighting, scene.center, scene.radius);
    let batch = loop_batch(lights::array_size(&plan.looped, s.shadow.map_size));
    let one_pass = (plan.single.is_empty() && plan.looped.len() <= batch)
        || (plan.looped.is_empty() && plan.single.len() == 1);
    one_pass
        && scene.objects.iter().all(|o| o.emissive.is_none())
        && !crate::render::Passes::read_luminance(s)
        && s.shading == crate::scene::Shading::Pbr
        && !floor
}

/// Whether a fused frame of `view` may be drawn forward ([`crate::Renderer::set_forward`]).
pub(super) fn forwardable(view: &View) -> bool {
    let s = &view.settings;
    s.lighting == crate::scene::LightingMode::Auto
        && !s.pass::<crate::render::ssao::SsaoSettings>().enabled
        && view.lights.len() <= FORWARD_LIGHTS
}

/// The passes a fused frame draws with.
type FusedPasses<'a> = (
    &'a mut ShadowPass,
    &'a mut LightingPass,
    &'a mut TonemapPass,
    &'a EnvironmentPass,
);

/// Steps 3-5 of a fused frame at once: the background tone-mapped, then on the objects'
/// pixels one draw of ambient + environment + lights + tone map + gamma into the 8-bit target
/// — over the G-buffer, or ([`Into::Forward`]) from the objects' own triangles, depth-tested.
/// An environment's own background is drawn after the objects, where none was — or, into
/// multisamples, by the resolve, into the tone-map pass's 8-bit target: then `true` is
/// returned, the final image drawn.
pub(super) fn fused_frame(
    post: &Post,
    (shadow, lighting, tonemap, environment): FusedPasses,
    (objects, view, clock): (&ObjectDraws, &View, &mut Clock),
    lit: Ambient,
    forward: bool,
) -> Result<bool> {
    let s = post.settings;
    // An environment's own background; into multisamples, the resolve draws it.
    let env = lit.environment.filter(|e| e.background_level.is_some());
    let into = match forward {
        true => Into::Forward(lit),
        false => Into::Fused(lit),
    };
    let holds = match (s.aa.multisamples(), s.aa.factor()) {
        (n, _) if n > 1 && forward => Holds::Multisamples(n),
        (_, 1) => Holds::Image,
        (_, k) => Holds::Samples(k),
    };
    let target = lighting.fused_target(objects.gbuffer, s.gamma == Gamma::Srgb, holds)?;
    let resolves = env.is_some() && matches!(holds, Holds::Multisamples(_));
    if forward {
        // The depth the objects' draws test (the G-buffer's, which is not drawn, or the
        // multisampled target's own); for the resolve, alpha 0 in every sample no object
        // covers.
        let depth = gl::Clear::DepthStencil(1.0, 0);
        match resolves {
            true => target
                .framebuffer
                .clear(&[depth, gl::Clear::Color(0, [0.0; 4])]),
            false => target.framebuffer.clear(&[depth]),
        }
    }
    if env.is_none() {
        tonemap.draw_background(post, target, s.ambient)?;
    }
    clock.lap(<crate::render::ambient::AmbientPass as Pass>::INFO.name);
    draw_lights(post.programs, shadow, lighting, objects, view, clock, into)?;
    let (Some(env), Some(target)) = (env, lighting.fused()) else {
        return Ok(false);
    };
    let vp = &objects.view_projection;
    if resolves {
        let image = tonemap.fit(post)?;
        let rect = objects.screen_rect(image.color.width(), image.color.height());
        environment.resolve_fused_background(post, (target, image), env, vp, rect)?;
    } else {
        environment.draw_fused_background(post, target, env, vp)?;
    }
    clock.lap(<EnvironmentPass as Pass>::INFO.name);
    Ok(resolves)
}

impl crate::Renderer {
    /// Lets a fused or forward frame whose lights and constants (the tone map's, the ambient
    /// colour, the environment's) are the last such frame's be drawn with them compiled into
    /// its program (on by default): the same image, drawn faster on llvmpipe, which reads a
    /// fragment shader's uniforms lane by lane; the program is compiled at the first repeat,
    /// and the last few are kept (`tests/compiled_in.rs`).
    pub fn set_lights_compiled_in(&mut self, on: bool) {
        self.passes.lighting.compiled_in.on = on;
    }

    /// How many programs with lights compiled in are kept.
    pub fn programs_with_lights_in(&self) -> usize {
        self.programs.compiled_with_define()
    }

    /// Whether the last frame drawn had its lights compiled in.
    pub fn last_frame_lights_compiled_in(&self) -> bool {
        // Every fused frame draws its lights through `draw_fused` or `draw_forward` once.
        self.fused_frame && self.passes.lighting.compiled_in.was.get()
    }
}
