#version 330 core
// lighting_loop.frag — the single-pass lighting mode (beyond the paper): up to MAX_LIGHTS
// lights in one pass, each shadowed by its layer of one shadow-map array, so the G-buffer and
// the material maps are read once per pixel instead of once per light. Same light and BRDF
// functions as lighting.frag (lights.glsl, brdf.glsl): the same luminance within float error.

#define MAX_LIGHTS 16

uniform sampler2D u_layer_a;
uniform sampler2D u_layer_b;
uniform sampler2D u_albedo;
uniform sampler2D u_metalness;
uniform sampler2D u_roughness;
uniform sampler2DArrayShadow u_shadow_maps;
uniform bool u_material_layer;  // the maps were sampled by the G-buffer pass into layers b, c
uniform sampler2D u_layer_c;

uniform vec3 u_camera_position;
uniform int u_count;
uniform mat4 u_vp[MAX_LIGHTS];          // world → the light's shadow clip space
uniform vec4 u_position_kind[MAX_LIGHTS];  // xyz position, w kind (0 point, 1 spot, 2 directional)
uniform vec4 u_direction_layer[MAX_LIGHTS]; // xyz direction, w shadow layer (-1: no shadow)
uniform vec4 u_color_cos[MAX_LIGHTS];   // xyz color * intensity; w cos(outer)
uniform vec4 u_cos_inner[MAX_LIGHTS];   // x cos(inner)
uniform int u_filter_taps;
uniform float u_filter_radius;
uniform float u_shadow_texel;

out vec4 o_luminance;

#include "brdf.glsl"
#include "material.glsl"
#include "lights.glsl"

float shadow_visibility(int i, vec3 P, mat2 rot) {
    float layer = u_direction_layer[i].w;
    if (layer < 0.0) return 1.0;
    vec4 clip = u_vp[i] * vec4(P, 1.0);
    if (clip.w <= 0.0) return 1.0;
    vec3 tc = clip.xyz / clip.w * 0.5 + 0.5;
    if (tc.z >= 1.0) return 1.0;
    int taps = max(u_filter_taps, 1);
    if (taps == 1) return texture(u_shadow_maps, vec4(tc.xy, layer, tc.z));
    float sum = 0.0;
    for (int k = 0; k < taps; k++) {
        vec2 o = poisson_tap(k, rot, u_filter_radius * u_shadow_texel);
        sum += texture(u_shadow_maps, vec4(tc.xy + o, layer, tc.z));
    }
    return sum / float(taps);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec4 a = texelFetch(u_layer_a, px, 0);
    vec4 b = texelFetch(u_layer_b, px, 0);
    vec3 P = a.xyz;
    vec3 N = normalize(vec3(a.w, b.x, b.y));
    vec2 uv = b.zw;
    // Read once for all the lights: this is what the mode saves.
    vec3 albedo;
    float metalness, roughness;
    if (u_material_layer) {
        albedo = texelFetch(u_layer_c, px, 0).rgb;
        roughness = b.z;
        metalness = b.w;
    } else {
        albedo = sample_material(u_albedo, uv).rgb;
        metalness = sample_material(u_metalness, uv).r;
        roughness = sample_material(u_roughness, uv).r;
    }
    vec3 V = normalize(u_camera_position - P);
    mat2 rot = disk_rotation();

    vec3 sum = vec3(0.0);
    for (int i = 0; i < u_count; i++) {
        vec3 L;
        vec3 radiance = incident_radiance(int(u_position_kind[i].w), u_position_kind[i].xyz,
                                          u_direction_layer[i].xyz,
                                          vec2(u_color_cos[i].w, u_cos_inner[i].x),
                                          u_color_cos[i].xyz, P, L);
        vec3 Lo = surface_shading(N, V, L, albedo, metalness, roughness) * radiance;
        sum += Lo * shadow_visibility(i, P, rot);
    }
    o_luminance = vec4(sum, 1.0);
}
