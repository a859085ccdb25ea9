#version 330 core
// environment.frag — light from an environment (beyond the paper), in three stages:
//
// STAGE 0, every frame: added (ONE, ONE) into the luminance buffer on every object's pixels,
// like one more light:
//   diffuse  = (1 - S) (1 - metalness) * albedo / pi * E(n)     E from 9 SH coefficients
//   specular = prefiltered(r, roughness) * S,  S = F0 * A + B   (the split sum, Karis 2013)
// times the AO (the object's map and SSAO), where r = reflect(-v, n), A and B the split-sum
// table of the paper's own specular BRDF (its direct-light k), the prefiltered radiance the
// environment convolved with the paper's GGX lobe at six roughnesses. Options: specular
// occlusion (Lagarde & de Rousiers 2014) instead of the AO on the specular, and energy
// compensation for multiple scattering (Fdez-Aguera 2019). u_mode 1 draws the background
// instead (the map, or a prefiltered level of it), 2 the irradiance E(n) / pi.
//
// STAGE 1 and 2, once per environment when the scene is uploaded (mirrored line for line by
// src/scene/environment.rs, which the tests compare against): one prefiltered level, and the
// split-sum table.

#include "brdf.glsl"

const float LEVELS = 6.0;

// The map's uv of direction d: the centre column is -Z, u grows towards +X, the top row is +Y.
vec2 direction_to_uv(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y, -1.0, 1.0)) / PI);
}

vec3 uv_to_direction(vec2 uv) {
    float phi = (uv.x - 0.5) * 2.0 * PI, theta = uv.y * PI;
    return vec3(sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi));
}

// The i-th of n points of the 2D Hammersley set.
vec2 hammersley(uint i, uint n) {
    uint b = (i << 16u) | (i >> 16u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xAAAAAAAAu) >> 1u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xCCCCCCCCu) >> 2u);
    b = ((b & 0x0F0F0F0Fu) << 4u) | ((b & 0xF0F0F0F0u) >> 4u);
    b = ((b & 0x00FF00FFu) << 8u) | ((b & 0xFF00FF00u) >> 8u);
    return vec2(float(i) / float(n), float(b) * 2.3283064365386963e-10);
}

// A GGX half vector around +Z for roughness r (alpha = r^2), drawn with density D(h) (n.h).
vec3 ggx_half(vec2 xi, float r) {
    float alpha = r * r;
    float phi = 2.0 * PI * xi.x;
    float cos_t = sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
    float sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    return vec3(sin_t * cos(phi), sin_t * sin(phi), cos_t);
}

// Two unit vectors completing n to an orthonormal frame (Duff et al. 2017).
void frame(vec3 n, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}

out vec4 o_out;

#if STAGE == 1
// One prefiltered level: each texel the radiance around its direction n, weighted by the
// paper's specular lobe at u_roughness with n = v = r (Karis's assumption), over u_samples
// GGX-distributed half vectors.
// u_samples 0: the map itself.
uniform sampler2D u_source; // the map, box-filtered to 256 x 128
uniform float u_roughness;
uniform int u_samples;
uniform vec2 u_size;        // the level's

void main() {
    vec3 n = uv_to_direction(gl_FragCoord.xy / u_size);
    vec3 t, b;
    frame(n, t, b);
    float r = clamp(u_roughness, MIN_ROUGHNESS, 1.0);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    uint count = uint(u_samples);
    for (uint i = 0u; i < count; i++) {
        vec3 h = ggx_half(hammersley(i, count), r);
        h = t * h.x + b * h.y + n * h.z;
        vec3 l = 2.0 * dot(n, h) * h - n;
        float NoL = dot(n, l);
        if (NoL > 0.0) {
            // With n = v the lobe's weight over l's density D / 4 is G1(n.l) (F left to the
            // table); Karis weighs by n.l instead.
            float w = G_SchlickGGX(NoL, r);
            sum += texture(u_source, direction_to_uv(normalize(l))).rgb * w;
            weight += w;
        }
    }
    o_out = vec4(weight > 0.0 ? sum / weight : texture(u_source, direction_to_uv(n)).rgb, 1.0);
}

#elif STAGE == 2
// The split-sum table: (A, B) with  integral of f cos = F0 * A + B  for the paper's specular
// BRDF, n.v across, roughness down, from 0 at the first texel's centre to 1 at the last's.
uniform int u_samples;
uniform vec2 u_size;

void main() {
    vec2 at = (gl_FragCoord.xy - 0.5) / (u_size - 1.0);
    float NoV = max(at.x, 1e-4);
    float r = clamp(at.y, MIN_ROUGHNESS, 1.0);
    vec3 v = vec3(sqrt(max(1.0 - NoV * NoV, 0.0)), 0.0, NoV);
    float A = 0.0, B = 0.0;
    uint count = uint(u_samples);
    for (uint i = 0u; i < count; i++) {
        vec3 h = ggx_half(hammersley(i, count), r);
        vec3 l = 2.0 * dot(v, h) * h - v;
        float NoL = l.z, NoH = max(h.z, 0.0), VoH = max(dot(v, h), 0.0);
        if (NoL <= 0.0) continue;
        // With h drawn from D (n.h), the estimator of D G F / (4 n.v n.l) n.l dw is
        // G v.h / (n.h n.v) F (the 0.001 of the denominator left out: < 0.1%).
        float g_vis = G_Smith(NoV, NoL, r) * VoH / max(NoH * NoV, 1e-12);
        float fc = pow(1.0 - VoH, 5.0);
        A += (1.0 - fc) * g_vis;
        B += fc * g_vis;
    }
    o_out = vec4(A / float(count), B / float(count), 0.0, 1.0);
}

#else
#include "gbuffer.glsl"
#include "ssao_sample.glsl"

uniform sampler2DArray u_prefiltered; // 6 roughness levels, equirectangular
uniform sampler2D u_lut;              // (A, B) by (n.v, roughness)
uniform sampler2D u_background;       // the sharp map
uniform vec3 u_sh[9];                 // irradiance, cosine-convolved
uniform float u_intensity;
uniform float u_rotation;             // radians about +Y, counter-clockwise from above
uniform vec3 u_camera_position;
uniform int u_mode;                   // 0 light on objects, 1 background, 2 irradiance / pi
uniform float u_background_level;     // background: < 0 the sharp map, else this roughness
uniform bool u_specular_occlusion;
uniform bool u_energy_compensation;
uniform mat4 u_inverse_view_projection;
uniform vec2 u_viewport;

// World direction into the environment's frame (undoes the rotation), then the map's uv.
vec2 env_uv(vec3 d) {
    float s = sin(-u_rotation), c = cos(-u_rotation);
    return direction_to_uv(vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z));
}

// E(n) from the 9 SH coefficients (Ramamoorthi & Hanrahan 2001).
vec3 irradiance(vec3 n) {
    float x = n.x, y = n.y, z = n.z;
    return u_sh[0] * 0.282095
         + u_sh[1] * 0.488603 * y + u_sh[2] * 0.488603 * z + u_sh[3] * 0.488603 * x
         + u_sh[4] * 1.092548 * x * y + u_sh[5] * 1.092548 * y * z
         + u_sh[6] * 0.315392 * (3.0 * z * z - 1.0) + u_sh[7] * 1.092548 * x * z
         + u_sh[8] * 0.546274 * (x * x - y * y);
}

// The prefiltered radiance towards r at a roughness between the levels (linear between two).
vec3 prefiltered(vec3 r, float roughness) {
    vec2 uv = env_uv(r);
    float level = clamp(roughness, 0.0, 1.0) * (LEVELS - 1.0);
    float l0 = floor(level);
    vec3 a = texture(u_prefiltered, vec3(uv, l0)).rgb;
    vec3 b = texture(u_prefiltered, vec3(uv, min(l0 + 1.0, LEVELS - 1.0))).rgb;
    return mix(a, b, level - l0);
}

// Specular occlusion from the ambient occlusion (Lagarde & de Rousiers 2014, eq. (35)).
float specular_occlusion(float NoV, float ao, float roughness) {
    return clamp(pow(NoV + ao, exp2(-16.0 * roughness - 1.0)) - 1.0 + ao, 0.0, 1.0);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    if (u_mode == 1) {
        vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
        vec4 far = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
        vec4 near = u_inverse_view_projection * vec4(ndc, -1.0, 1.0);
        vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
        vec3 map = u_background_level < 0.0 ? texture(u_background, env_uv(d)).rgb
                                            : prefiltered(d, u_background_level);
        o_out = vec4(map * u_intensity, 1.0);
        return;
    }
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
    if (u_mode == 2) {
        o_out = vec4(irradiance(s.N) * u_intensity / PI, 1.0);
        return;
    }
    vec3 V = normalize(u_camera_position - s.P);
    float NoV = clamp(dot(s.N, V), 1e-4, 1.0);
    float roughness = clamp(m.roughness, MIN_ROUGHNESS, 1.0);
    // The lobe's dominant direction: a rough lobe leans from the mirror direction towards
    // the normal (Lagarde & de Rousiers 2014, listing 22; a = alpha).
    float a = roughness * roughness;
    float smoothness = 1.0 - a;
    vec3 R = normalize(mix(s.N, reflect(-V, s.N), smoothness * (sqrt(smoothness) + a)));
    vec3 F0 = mix(vec3(0.04), m.albedo, m.metalness);
    vec2 lut_size = vec2(textureSize(u_lut, 0));
    vec2 ab = texture(u_lut, (vec2(NoV, roughness) * (lut_size - 1.0) + 0.5) / lut_size).rg;
    vec3 S = F0 * ab.x + ab.y;
    vec3 E = irradiance(s.N);
    vec3 specular = prefiltered(R, roughness) * S;
    vec3 kD = vec3(1.0) - S;
    if (u_energy_compensation) {
        // Fdez-Aguera 2019: the light single scattering loses (1 - Ess) comes back, scattered
        // again, as  Fms Ems  times the cosine-weighted mean radiance E / pi.
        float Ess = ab.x + ab.y;
        float Ems = 1.0 - Ess;
        vec3 Favg = F0 + (1.0 - F0) / 21.0;
        vec3 Fms = S * Favg / (1.0 - Ems * Favg);
        specular += Fms * Ems * E / PI;
        kD = vec3(1.0) - (S + Fms * Ems);
    }
    vec3 diffuse = kD * (1.0 - m.metalness) * m.albedo / PI * E;
    float ao = m.occlusion * ssao_factor(px, s.P);
    float so = u_specular_occlusion ? specular_occlusion(NoV, ao, roughness) : ao;
    o_out = vec4((diffuse * ao + specular * so) * u_intensity, 1.0);
}
#endif
