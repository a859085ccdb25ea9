//! The lighting pass's programs: the per-light and loop passes, the teaching views' terms,
//! the bench's floor, the fused and forward frames, and the defines they vary by.

use super::GpuLight;
use crate::render::shared::{ENVIRONMENT, GAMMA_POWER, MATERIAL, OPERATOR, SCALAR_MAPS, SSAO};
use crate::render::{Define, Shader};
use crate::scene::LOOP_LIGHTS;

/// The kind of shadow map a pass looks up and how it filters it ([`shadow_lookup`]).
pub(super) const SHADOW_LOOKUP: Define = Define {
    name: "SHADOW_LOOKUP",
    values: &[0, 1, 2, 3],
};

/// One light a pass (the paper's, with a cube map where it needs one), or the loop's
/// [`LOOP_LIGHTS`].
pub(super) const MAX_LIGHTS: Define = Define {
    name: "MAX_LIGHTS",
    values: &[1, LOOP_LIGHTS as i32],
};

/// [`MAX_LIGHTS`]' value for a pass of `lights`: the one-light program for one light (or none:
/// a fused frame of the ambient term or an environment alone), else the loop's.
pub(super) fn max_lights(lights: &[GpuLight]) -> i32 {
    match lights.len() {
        0 | 1 => 1,
        _ => LOOP_LIGHTS as i32,
    }
}

/// Cook-Torrance (or Blinn-Phong: `SHADING 1`) for one light per pass, the paper's, or a loop
/// over up to [`LOOP_LIGHTS`] (`MAX_LIGHTS 32`, whose lights never have cube maps). Compiled
/// in, not chosen by uniforms: llvmpipe runs both sides of a uniform branch, which cost the
/// PBR frame the Blinn-Phong and cube code at every pixel (docs/performance.md).
pub(super) static LIGHTING: Shader = Shader::fullscreen("lighting", "lighting.frag").varying(&[
    MAX_LIGHTS,
    Define::flag("SHADING"),
    MATERIAL,
    SHADOW_LOOKUP,
]);
/// One factor of the BRDF, for the teaching views.
pub(super) static TERMS: Shader =
    Shader::fullscreen("lighting_terms", "lighting.frag").fixed(&["MAX_LIGHTS 1", "TERM_VIEW 1"]);
/// The bench's floor: the lighting pass's reads and blending, none of its math.
pub(super) static FLOOR: Shader = Shader::fullscreen("floor", "floor.frag");
/// The forward frame (`FORWARD 1`): the fused frame's draw, from the objects' own triangles.
pub(super) static FORWARD: Shader =
    Shader::new("lighting_forward", "gbuffer.vert", "lighting.frag")
        .fixed(&["FUSED 1", "FORWARD 1"])
        .varying(&[
            MAX_LIGHTS,
            OPERATOR,
            Define::flag("COVERAGE"),
            ENVIRONMENT,
            // The factors alone or the maps at the fragment's uv (never the material layer).
            Define::flag("MATERIAL"),
            SHADOW_LOOKUP,
            GAMMA_POWER,
            // Into a multisampled target on llvmpipe: depth tested after the shader.
            Define::flag("MULTISAMPLED"),
            SCALAR_MAPS,
        ]);
/// The fused frame (`FUSED 1`): ambient and the environment's light (`ENVIRONMENT`), the
/// lights (one with its cube map, or the loop), tone map (`OPERATOR`, as the final pass
/// numbers them) and gamma (`GAMMA_POWER`) in one draw; PBR shading.
pub(super) static FUSED: Shader = Shader::fullscreen("lighting_fused", "lighting.frag")
    .fixed(&["FUSED 1"])
    .varying(&[
        MAX_LIGHTS,
        OPERATOR,
        SSAO,
        ENVIRONMENT,
        MATERIAL,
        SHADOW_LOOKUP,
        GAMMA_POWER,
    ]);
