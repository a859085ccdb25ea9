#version 330 core
// ambient.frag — the ambient term, once per covered pixel, unshadowed: ambient * albedo.
// Drawn per object with a stencil test, so that object's albedo map is the one bound.
// The background keeps the ambient colour the luminance buffer was cleared to.

uniform sampler2D u_layer_b;
uniform sampler2D u_albedo;
uniform vec3 u_ambient;
uniform bool u_material_layer;  // albedo already sampled into layer c by the G-buffer pass
uniform sampler2D u_layer_c;

out vec4 o_luminance;

#include "material.glsl"

void main() {
    vec4 b = texelFetch(u_layer_b, ivec2(gl_FragCoord.xy), 0);
    vec2 uv = b.zw;
    vec3 albedo = u_material_layer ? texelFetch(u_layer_c, ivec2(gl_FragCoord.xy), 0).rgb
                                   : sample_material(u_albedo, uv).rgb;
    o_luminance = vec4(u_ambient * albedo, 1.0);
}
