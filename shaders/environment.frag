#version 330 core
// environment.frag — light from an environment (beyond the paper), in three stages:
//
// STAGE 0, every frame: added (ONE, ONE) into the luminance buffer on every object's pixels,
// like one more light:
//   diffuse  = (1 - S) (1 - metalness) * albedo / pi * E(n)     E from the irradiance map
//   specular = prefiltered(r, roughness) * S,  S = F0 * A + B   (the split sum, Karis 2013)
// times the AO (the object's map and SSAO), where r leans from reflect(-v, n) towards n, A and
// B the split-sum table of the paper's own specular BRDF (its direct-light k), E the map
// convolved with the cosine (computed on the CPU, every texel of the map counted), and the
// prefiltered radiance the map convolved with the paper's GGX lobe: a mip chain whose level
// j, half as wide as the one before, is filtered at twice its alpha; below the first level's
// alpha the map itself, at its own resolution. Options: specular occlusion (Lagarde & de
// Rousiers 2014) instead of the AO on the specular, and energy compensation for multiple
// scattering (Fdez-Aguera 2019). MODE 1 draws the background instead (the map, or a
// prefiltered level of it), MODE 2 the irradiance E(n) / pi. The maps are half floats divided by a
// power of two (u_intensity carries it back), so a sun of 10^6 is neither infinity nor lost.
//
// STAGE 1 and 2, once per environment when the scene is uploaded (mirrored line for line by
// src/scene/environment/prefilter.rs, which the tests compare against): one prefiltered level, and the
// split-sum table.

#include "brdf.glsl"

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

// A GGX half vector around +Z for alpha (roughness^2), drawn with density D(h) (n.h).
vec3 ggx_half(vec2 xi, float alpha) {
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
// paper's specular lobe at u_alpha with n = v = r (Karis's assumption), over u_samples
// GGX-distributed half vectors; each sample reads the source's mip level whose texels are its
// share of the lobe (filtered importance sampling, Krivanek & Colbert 2008):
//   lod = 1/2 log2(omega_s / omega_p) + bias,  omega_s = 1 / (N pdf),  pdf = D(h) / 4,
// omega_p a level-0 texel's solid angle at l. A sun then lands in every sample's footprint
// that covers it, instead of in a few samples at full brightness (fireflies).
uniform sampler2D u_source; // the map and its mip chain
uniform vec2 u_source_size; // its level 0's
uniform float u_lod_bias;
uniform float u_alpha;
uniform int u_samples;
uniform vec2 u_size;        // the level's

void main() {
    vec3 n = uv_to_direction(gl_FragCoord.xy / u_size);
    vec3 t, b;
    frame(n, t, b);
    float r = clamp(sqrt(u_alpha), MIN_ROUGHNESS, 1.0);
    float alpha = r * r;
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    uint count = uint(u_samples);
    for (uint i = 0u; i < count; i++) {
        vec3 h = ggx_half(hammersley(i, count), alpha);
        float NoH = h.z;
        h = t * h.x + b * h.y + n * h.z;
        vec3 l = 2.0 * dot(n, h) * h - n;
        float NoL = dot(n, l);
        if (NoL > 0.0) {
            l = normalize(l);
            float pdf = D_GGX(NoH, r) / 4.0;
            float omega_s = 1.0 / (float(count) * pdf);
            float sin_theta = max(sqrt(max(1.0 - l.y * l.y, 0.0)), 1.0 / u_source_size.y);
            float omega_p = (2.0 * PI / u_source_size.x) * (PI / u_source_size.y) * sin_theta;
            float lod = max(0.5 * log2(omega_s / omega_p) + u_lod_bias, 0.0);
            // With n = v the lobe's weight over l's density D / 4 is G1(n.l) (F left to the
            // table); Karis weighs by n.l instead.
            float w = G_SchlickGGX(NoL, r);
            sum += textureLod(u_source, direction_to_uv(l), lod).rgb * w;
            weight += w;
        }
    }
    o_out = vec4(weight > 0.0 ? sum / weight : textureLod(u_source, direction_to_uv(n), 0.0).rgb, 1.0);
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
        vec3 h = ggx_half(hammersley(i, count), r * r);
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

uniform sampler2D u_prefiltered;      // mip level j at alpha u_first_alpha * 2^j
uniform sampler2D u_lut;              // (A, B) by (n.v, roughness)
uniform sampler2D u_map;              // the map itself (level 0 of its chain)
uniform sampler2D u_irradiance;       // E(n), the map convolved with the cosine
uniform float u_first_alpha;          // the first prefiltered level's
uniform float u_last_level;
uniform float u_intensity;            // times the power of two the maps were divided by
uniform float u_rotation;             // radians about +Y, counter-clockwise from above
uniform vec3 u_camera_position;
#ifndef MODE
#define MODE 0
#endif
#ifndef SUN
#define SUN 1
#endif
// MODE (compiled in): 0 light on objects, 1 background, 2 irradiance / pi; SUN 0: no sun
// (llvmpipe would run the unused modes' and the sun's code at every pixel otherwise).
uniform float u_background_level;     // background: < 0 the sharp map, else this roughness
uniform bool u_specular_occlusion;
uniform bool u_energy_compensation;
uniform mat4 u_inverse_view_projection;
uniform vec2 u_viewport;
uniform vec3 u_sun_direction;         // world, unit
uniform vec3 u_sun_irradiance;        // in the maps' units; 0 without a sun
uniform float u_sun_radius;           // radians

// World direction into the environment's frame (undoes the rotation), then the map's uv.
vec2 env_uv(vec3 d) {
    float s = sin(-u_rotation), c = cos(-u_rotation);
    return direction_to_uv(vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z));
}

// E(n), in the environment's frame like every other lookup.
vec3 irradiance(vec3 n) {
    return textureLod(u_irradiance, env_uv(n), 0.0).rgb;
}

// The prefiltered radiance towards r at a roughness: the chain at lod log2(alpha / alpha_0)
// (trilinear between the two levels around it); below the first level's alpha, the map itself
// mixed with that level by alpha / alpha_0. Explicit lods: no seam where u wraps.
vec3 prefiltered(vec3 r, float roughness) {
    vec2 uv = env_uv(r);
    float alpha = roughness * roughness;
    float lod = log2(alpha / u_first_alpha);
    vec3 blurred = textureLod(u_prefiltered, uv, clamp(lod, 0.0, u_last_level)).rgb;
    vec3 sharp = textureLod(u_map, uv, 0.0).rgb;
    return lod < 0.0 ? mix(sharp, blurred, alpha / u_first_alpha) : blurred;
}

// The sun, taken out of the maps on the CPU, lit as a light of its own with the paper's whole
// BRDF (no split sum): its irradiance E_sun times f(n, v, l_sun) n.l, with D that of the disc
// it subtends rather than of its centre: the disc's half vectors span radius / 2 around
// h = (v + l_sun) / |v + l_sun|, so D is taken at the one of them nearest n, and capped at a
// disc's own peak 1 / (pi (alpha^2 + (radius / 2)^2)). A mirror then shows a disc of the
// sun's radiance with the true lobe's tails around it; a rough surface a point light's
// highlight. Diffuse and specular apart, for the occlusions.
void sun_light(Surface s, SurfaceMaterial m, vec3 V, out vec3 diffuse, out vec3 specular) {
    float NoL = dot(s.N, u_sun_direction);
    diffuse = vec3(0.0);
    specular = vec3(0.0);
#if !SUN
    return;
#endif
    if (NoL <= 0.0 || u_sun_irradiance == vec3(0.0)) return;
    BrdfTerms t = brdf_terms(s.N, V, u_sun_direction, m.albedo, m.metalness, m.roughness);
    float r = clamp(m.roughness, MIN_ROUGHNESS, 1.0);
    float a2 = r * r * r * r;
    vec3 H = normalize(V + u_sun_direction);
    float theta = acos(clamp(dot(s.N, H), -1.0, 1.0));
    float nearest = cos(max(theta - 0.5 * u_sun_radius, 0.0));
    float d = nearest * nearest * (a2 - 1.0) + 1.0;
    float D = min(a2 / (PI * d * d), 1.0 / (PI * (a2 + 0.25 * u_sun_radius * u_sun_radius)));
    diffuse = t.diffuse * t.NoL * u_sun_irradiance;
    specular = t.specular * (D / t.D) * t.NoL * u_sun_irradiance;
}

// The sun's irradiance on a surface facing n.
vec3 sun_irradiance(vec3 n) {
#if !SUN
    return vec3(0.0);
#endif
    return u_sun_irradiance * max(dot(n, u_sun_direction), 0.0);
}

// The sun's disc seen towards d: its radiance where d is within its radius.
vec3 sun_disc(vec3 d) {
#if !SUN
    return vec3(0.0);
#endif
    float omega = 2.0 * PI * (1.0 - cos(u_sun_radius));
    return dot(d, u_sun_direction) >= cos(u_sun_radius) && omega > 0.0
        ? u_sun_irradiance / omega : vec3(0.0);
}

// Specular occlusion from the ambient occlusion (Lagarde & de Rousiers 2014, eq. (35)).
float specular_occlusion(float NoV, float ao, float roughness) {
    return clamp(pow(NoV + ao, exp2(-16.0 * roughness - 1.0)) - 1.0 + ao, 0.0, 1.0);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
#if MODE == 1
    {
        vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
        vec4 far = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
        vec4 near = u_inverse_view_projection * vec4(ndc, -1.0, 1.0);
        vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
        vec3 map = u_background_level < 0.0 ? textureLod(u_map, env_uv(d), 0.0).rgb + sun_disc(d)
                                            : prefiltered(d, u_background_level);
        o_out = vec4(map * u_intensity, 1.0);
        return;
    }
#endif
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
#if MODE == 2
    o_out = vec4((irradiance(s.N) + sun_irradiance(s.N)) * u_intensity / PI, 1.0);
    return;
#endif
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
        specular += Fms * Ems * (E + sun_irradiance(s.N)) / PI;
        kD = vec3(1.0) - (S + Fms * Ems);
    }
    vec3 diffuse = kD * (1.0 - m.metalness) * m.albedo / PI * E;
    float ao = m.occlusion * ssao_factor(px, s.P);
    float so = u_specular_occlusion ? specular_occlusion(NoV, ao, roughness) : ao;
    vec3 sun_diffuse, sun_specular;
    sun_light(s, m, V, sun_diffuse, sun_specular);
    diffuse += sun_diffuse;
    specular += sun_specular;
    o_out = vec4((diffuse * ao + specular * so) * u_intensity, 1.0);
}
#endif
