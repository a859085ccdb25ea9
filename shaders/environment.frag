#version 330 core
// environment.frag — light from an environment (beyond the paper), added (ONE, ONE) into the
// luminance buffer on every object's pixels, like one more light:
//   diffuse  = (1 - S) (1 - metalness) * albedo / pi * E(n)     E from 9 SH coefficients
//   specular = prefiltered(r, roughness) * S,  S = F0 * A + B   (the split sum, Karis 2013)
// times the object's AO map, where r = reflect(-v, n), A and B the split-sum table of the
// paper's own specular BRDF (its direct-light k), the prefiltered radiance the environment
// convolved with the paper's GGX lobe at six roughnesses (src/scene/environment.rs).
// Mode 1 draws the background instead: the map itself where no object is (stencil 0).

#include "gbuffer.glsl"
#include "brdf.glsl"

uniform sampler2DArray u_prefiltered; // 6 roughness levels, equirectangular
uniform sampler2D u_lut;              // (A, B) by (n.v, roughness)
uniform sampler2D u_background;       // the sharp map
uniform vec3 u_sh[9];                 // irradiance, cosine-convolved
uniform float u_intensity;
uniform float u_rotation;             // radians about +Y, counter-clockwise from above
uniform vec3 u_camera_position;
uniform int u_mode;                   // 0 objects, 1 background
uniform mat4 u_inverse_view_projection;
uniform vec2 u_viewport;

out vec4 o_luminance;

// World direction into the environment's frame (undoes the rotation), then the map's uv:
// the centre column is -Z, u grows towards +X, the top row is +Y.
vec2 env_uv(vec3 d) {
    float s = sin(-u_rotation), c = cos(-u_rotation);
    d = vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z);
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y, -1.0, 1.0)) / PI);
}

vec3 irradiance(vec3 n) {
    float x = n.x, y = n.y, z = n.z;
    return u_sh[0] * 0.282095
         + u_sh[1] * 0.488603 * y + u_sh[2] * 0.488603 * z + u_sh[3] * 0.488603 * x
         + u_sh[4] * 1.092548 * x * y + u_sh[5] * 1.092548 * y * z
         + u_sh[6] * 0.315392 * (3.0 * z * z - 1.0) + u_sh[7] * 1.092548 * x * z
         + u_sh[8] * 0.546274 * (x * x - y * y);
}

vec3 prefiltered(vec3 r, float roughness) {
    vec2 uv = env_uv(r);
    float level = clamp(roughness, 0.0, 1.0) * 5.0;
    float l0 = floor(level);
    vec3 a = texture(u_prefiltered, vec3(uv, l0)).rgb;
    vec3 b = texture(u_prefiltered, vec3(uv, min(l0 + 1.0, 5.0))).rgb;
    return mix(a, b, level - l0);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    if (u_mode == 1) {
        vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
        vec4 far = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
        vec4 near = u_inverse_view_projection * vec4(ndc, -1.0, 1.0);
        vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
        o_luminance = vec4(texture(u_background, env_uv(d)).rgb * u_intensity, 1.0);
        return;
    }
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
    vec3 V = normalize(u_camera_position - s.P);
    float NoV = clamp(dot(s.N, V), 1e-4, 1.0);
    float roughness = clamp(m.roughness, MIN_ROUGHNESS, 1.0);
    vec3 R = reflect(-V, s.N);
    vec3 F0 = mix(vec3(0.04), m.albedo, m.metalness);
    vec2 ab = texture(u_lut, vec2(NoV, roughness)).rg;
    vec3 S = F0 * ab.x + ab.y;
    vec3 specular = prefiltered(R, roughness) * S;
    vec3 diffuse = (vec3(1.0) - S) * (1.0 - m.metalness) * m.albedo / PI * irradiance(s.N);
    o_luminance = vec4((diffuse + specular) * m.occlusion * u_intensity, 1.0);
}
