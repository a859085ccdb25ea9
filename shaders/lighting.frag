#version 330 core
// lighting.frag — one light's contribution, added (ONE, ONE) into the luminance buffer.
// Reads the 6 textures of the paper: G-buffer layers a and b, albedo, metalness, roughness,
// and the light's shadow map (hardware depth comparison).

uniform sampler2D u_layer_a;
uniform sampler2D u_layer_b;
uniform sampler2D u_albedo;    // linear (decoded from sRGB when loaded)
uniform sampler2D u_metalness; // first channel
uniform sampler2D u_roughness; // first channel
uniform sampler2DShadow u_shadow_map;

uniform vec3 u_camera_position;
uniform vec3 u_light_position;
uniform vec3 u_light_color;     // color * intensity
uniform mat4 u_light_view_projection;

out vec4 o_luminance;

#include "brdf.glsl"
#include "material.glsl"

// 1 where the light reaches P, 0 in shadow; bilinear comparison gives a 2x2 PCF edge.
// Points outside the light's frustum read the border (depth 1) and count as lit.
float shadow_visibility(vec3 P) {
    vec4 clip = u_light_view_projection * vec4(P, 1.0);
    if (clip.w <= 0.0) return 1.0;
    vec3 ndc = clip.xyz / clip.w;
    vec3 tc = ndc * 0.5 + 0.5;
    if (tc.z >= 1.0) return 1.0;
    return texture(u_shadow_map, tc);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(u_layer_a, px, 0);
    vec4 b = texelFetch(u_layer_b, px, 0);
    vec3 P = a.xyz;
    vec3 N = normalize(vec3(a.w, b.x, b.y));
    vec2 uv = b.zw;

    vec3 albedo = sample_material(u_albedo, uv).rgb;
    float metalness = sample_material(u_metalness, uv).r;
    float roughness = sample_material(u_roughness, uv).r;

    vec3 V = normalize(u_camera_position - P);
    vec3 to_light = u_light_position - P;
    float distance2 = dot(to_light, to_light);
    vec3 L = to_light * inversesqrt(distance2);

    // A point light: radiance falls off with the inverse square of the distance.
    vec3 radiance = u_light_color / distance2;

    vec3 Lo = surface_shading(N, V, L, albedo, metalness, roughness) * radiance;
    o_luminance = vec4(Lo * shadow_visibility(P), 1.0);
}
