//! The CPU twins of the shaders, one file per shader file and named after it, in f64: the
//! tests render on the GPU and compare against these, so a change to one side without the
//! other fails them. Nothing the renderer runs depends on them.
//!
//! | shader | twin |
//! |---|---|
//! | `shaders/brdf.glsl` | [`brdf`]: D, G, F, the lobes, the directional albedo, Blinn-Phong |
//! | `shaders/lights.glsl` (+ the lighting pass's sum) | [`lights`]: falloff, the spot cone, a light's radiance off a surface |
//! | `shaders/tonemap.frag` | [`tonemap`]: every tone mapper, the paper's byte |
//! | `shaders/environment.frag` (stages 1, 2) | [`environment`]: the prefiltered chain, the split-sum table |

pub mod brdf;
pub mod environment;
pub mod lights;
pub mod tonemap;
