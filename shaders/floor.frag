#version 330 core
// floor.frag — for `pbr-gl bench` only: reads exactly what lighting.frag reads (G-buffer
// layers a and b, albedo, metalness, roughness, one shadow comparison) and blends, with none of
// the shading math. The lighting pass's time over this one's is what the math costs.

uniform sampler2D u_layer_a;
uniform sampler2D u_layer_b;
uniform sampler2D u_albedo;
uniform sampler2D u_metalness;
uniform sampler2D u_roughness;
uniform sampler2DShadow u_shadow_map;

out vec4 o_luminance;

#include "material.glsl"

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(u_layer_a, px, 0);
    vec4 b = texelFetch(u_layer_b, px, 0);
    vec3 albedo = sample_material(u_albedo, b.zw).rgb;
    float metalness = sample_material(u_metalness, b.zw).r;
    float roughness = sample_material(u_roughness, b.zw).r;
    float shadow = texture(u_shadow_map, vec3(fract(a.xz), 0.5));
    // A tiny sum of everything read, so that no read can be optimised away.
    o_luminance = vec4((a.xyz + b.xyz + albedo + metalness + roughness + shadow) * 1e-20, 1.0);
}
