#version 330 core
// ambient.frag — the ambient term, once per covered pixel, unshadowed:
//   ambient * albedo * occlusion * ssao
// where occlusion is the object's AO map (1 without one) and ssao the screen-space ambient
// occlusion pass's result (1 when it is off), upsampled here. Neither touches the direct lights.
// The background keeps the ambient colour the luminance buffer was cleared to.

#include "gbuffer.glsl"

uniform vec3 u_ambient;
#include "ssao_sample.glsl"

out vec4 o_luminance;

// ZERO 1: no ambient light (an environment's replaces it), so nothing to read.
#ifndef ZERO
#define ZERO 0
#endif

void main() {
#if ZERO
    o_luminance = vec4(0.0, 0.0, 0.0, 1.0);
    return;
#endif
    ivec2 px = ivec2(gl_FragCoord.xy);
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
    o_luminance = vec4(u_ambient * m.albedo * m.occlusion * ssao_factor(px, s.P), 1.0);
}
