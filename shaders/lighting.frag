#version 330 core
// lighting.frag — one light's contribution, added (ONE, ONE) into the luminance buffer.
// Reads the 6 textures of the paper: G-buffer layers a and b, albedo, metalness, roughness,
// and the light's shadow map (hardware depth comparison) — a 2D map, or a cube map for a point
// light that needs one.

uniform sampler2D u_layer_a;
uniform sampler2D u_layer_b;
uniform sampler2D u_albedo;    // linear (decoded from sRGB when loaded)
uniform sampler2D u_metalness; // first channel
uniform sampler2D u_roughness; // first channel
uniform sampler2DShadow u_shadow_map;
uniform samplerCubeShadow u_shadow_cube;
uniform bool u_material_layer;  // the maps were sampled by the G-buffer pass into layers b, c
uniform sampler2D u_layer_c;

uniform vec3 u_camera_position;

uniform int u_light_kind;       // 0 point, 1 spot, 2 directional
uniform vec3 u_light_position;
uniform vec3 u_light_direction; // spot axis / directional travel direction (unit)
uniform vec2 u_spot_cos;        // cos(outer), cos(inner)
uniform vec3 u_light_color;     // color * intensity

uniform int u_shadow_mode;      // 0 none, 1 2D map, 2 cube map
uniform mat4 u_light_view_projection;
uniform float u_shadow_far;     // cube map: stored depth = distance / far
uniform float u_cube_bias;      // cube map: depth bias in stored units
uniform int u_filter_taps;      // 1: one hardware comparison; more: a rotated Poisson disk
uniform float u_filter_radius;  // disk radius in shadow-map texels
uniform float u_shadow_texel;   // 1 / map size

out vec4 o_luminance;

#include "brdf.glsl"
#include "material.glsl"
#include "lights.glsl"

// 1 where the light reaches P, 0 in shadow. One bilinear hardware comparison gives a 2x2 PCF
// edge; with u_filter_taps > 1, the comparisons of a rotated Poisson disk are averaged.
// Points outside a 2D map's frustum read its border (depth 1) and count as lit.
float shadow_visibility(vec3 P) {
    if (u_shadow_mode == 0) return 1.0;
    mat2 rot = disk_rotation();
    int taps = max(u_filter_taps, 1);
    float sum = 0.0;
    if (u_shadow_mode == 2) {
        vec3 d = P - u_light_position;
        float ref = length(d) / u_shadow_far - u_cube_bias;
        // Offsets in the plane across d, scaled to the texel size at that distance.
        vec3 n = normalize(d);
        vec3 t = normalize(abs(n.y) < 0.99 ? cross(n, vec3(0, 1, 0)) : cross(n, vec3(1, 0, 0)));
        vec3 b = cross(n, t);
        float r = taps > 1 ? u_filter_radius * 2.0 * u_shadow_texel : 0.0;
        for (int i = 0; i < taps; i++) {
            vec2 o = poisson_tap(i, rot, r);
            sum += texture(u_shadow_cube, vec4(n + t * o.x + b * o.y, ref));
        }
        return sum / float(taps);
    }
    vec4 clip = u_light_view_projection * vec4(P, 1.0);
    if (clip.w <= 0.0) return 1.0;
    vec3 tc = clip.xyz / clip.w * 0.5 + 0.5;
    if (tc.z >= 1.0) return 1.0;
    if (taps == 1) return texture(u_shadow_map, tc);
    for (int i = 0; i < taps; i++) {
        vec2 o = poisson_tap(i, rot, u_filter_radius * u_shadow_texel);
        sum += texture(u_shadow_map, vec3(tc.xy + o, tc.z));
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
    vec3 L;
    vec3 radiance = incident_radiance(u_light_kind, u_light_position, u_light_direction,
                                      u_spot_cos, u_light_color, P, L);

    vec3 Lo = surface_shading(N, V, L, albedo, metalness, roughness) * radiance;
    o_luminance = vec4(Lo * shadow_visibility(P), 1.0);
}
