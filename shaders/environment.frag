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

#include "environment.glsl"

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
// paper's specular lobe at u_alpha with n = v = r (Karis's assumption), over GGX-distributed
// half vectors; each sample reads the source's mip level whose texels are its share of the
// lobe (filtered importance sampling, Krivanek & Colbert 2008):
//   lod = 1/2 log2(omega_s / omega_p) + bias,  omega_s = 1 / (N pdf),  pdf = D(h) / 4,
// omega_p a level-0 texel's solid angle at l. A sun then lands in every sample's footprint
// that covers it, instead of in a few samples at full brightness (fireflies).
// The half vectors around +Z and the part of their lod that is the same at every texel,
// 1/2 log2(omega_s) + bias, are tabulated on the CPU (`prefilter_table` in
// src/scene/environment/levels.rs: the Hammersley set, those with n.l > 0): here each is
// turned into the texel's frame, and omega_p = (2 pi / w)(pi / h) sin(theta_l) added.
layout(std140) uniform PrefilterSamples {
    vec4 u_table[1024]; // h (xyz), the lod's constant part (w); MAX_PREFILTER_SAMPLES
};
uniform int u_count;        // the table's samples for this level
uniform sampler2D u_source; // the map and its mip chain
uniform vec2 u_source_size; // its level 0's
uniform float u_alpha;
uniform vec2 u_size;        // the level's

void main() {
    vec3 n = uv_to_direction(gl_FragCoord.xy / u_size);
    vec3 t, b;
    frame(n, t, b);
    float r = clamp(sqrt(u_alpha), MIN_ROUGHNESS, 1.0);
    // log2 of omega_p / sin(theta): the texel's solid angle on the equator.
    float log_texel = log2((2.0 * PI / u_source_size.x) * (PI / u_source_size.y));
    float min_sin2 = 1.0 / (u_source_size.y * u_source_size.y);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int i = 0; i < u_count; i++) {
        vec4 s = u_table[i];
        vec3 h = t * s.x + b * s.y + n * s.z;
        vec3 l = 2.0 * dot(n, h) * h - n;
        float NoL = dot(n, l);
        if (NoL > 0.0) {
            l = normalize(l);
            // sin(theta_l), at least a row's: 1/2 log2 of it is 1/4 log2 of its square.
            float sin2 = max(1.0 - l.y * l.y, min_sin2);
            float lod = max(s.w - 0.5 * log_texel - 0.25 * log2(sin2), 0.0);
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
// Stage 0's lookups and sums are environment.glsl's (the fused frame's lighting.frag shares
// them); here they are drawn over the G-buffer.
#include "ssao_sample.glsl"

#ifndef MODE
#define MODE 0
#endif
// MODE (compiled in): 0 light on objects, 1 background, 2 irradiance / pi (llvmpipe would run
// the unused modes' code at every pixel otherwise). FUSED 1 (the fused and forward frames'
// background, MODE 1 only): tone-mapped and gamma-encoded, as tonemap.frag would. SAMPLES n
// (with FUSED 1): the multisampled frame's resolve and background at once — each of the
// frame's n samples a pixel (compiled in) that no object covered (alpha 0) takes the
// background, computed once for the pixel instead of once a sample behind the objects, then
// their mean is encoded (tonemap.frag's RESOLVE 2 does the same without a background).
// UPSAMPLED 1 (with SAMPLES, a blurred background only): that background is not computed here
// but read bilinearly from u_background, which FUSED 1 without SAMPLES drew — tone-mapped,
// before the gamma — at a lower resolution, a texel no wider than a sixteenth of the blur
// (`background_upsampling` in src/render/shared/rays.rs): the view ray, the map's uv, its
// trilinear read and the tone map once a texel of up to 4 x 4 pixels instead of at each.
#ifndef UPSAMPLED
#define UPSAMPLED 0
#endif
#ifndef FUSED
#define FUSED 0
#endif
#ifndef SAMPLES
#define SAMPLES 0
#endif
#if FUSED
#include "tonemap.glsl"
#endif
#if SAMPLES
uniform sampler2DMS u_frame; // display values, linear (8-bit sRGB ones decoded by the fetch)
#endif
#if UPSAMPLED
uniform sampler2D u_background; // the background's display values, at a lower resolution
#endif
uniform vec3 u_camera_position;
uniform float u_background_level;     // background: < 0 the sharp map, else this roughness
uniform vec3 u_view_rays[3];           // background: the view ray's x, y and constant terms
uniform vec2 u_viewport;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
#if MODE == 1
#if UPSAMPLED
    vec3 shown = texture(u_background, gl_FragCoord.xy / u_viewport).rgb;
#else
    vec3 background = environment_background(gl_FragCoord.xy, u_viewport, u_view_rays,
                                             u_background_level);
#endif
#if FUSED
#if !UPSAMPLED
    vec3 shown = tone_mapped(background);
#endif
#if SAMPLES
    vec3 sum = vec3(0.0);
    for (int i = 0; i < SAMPLES; ++i) {
        vec4 c = texelFetch(u_frame, px, i);
        sum += mix(shown, c.rgb, c.a);
    }
    shown = sum / float(SAMPLES);
#endif
    o_out = vec4(gamma_encoded(shown), 1.0);
#else
    o_out = vec4(background, 1.0);
#endif
    return;
#endif
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
#if MODE == 2
    o_out = vec4((irradiance(s.N) + sun_irradiance(s.N)) * u_intensity / PI, 1.0);
    return;
#endif
    vec3 V = normalize(u_camera_position - s.P);
    o_out = vec4(environment_light(s, m, V, m.occlusion * ssao_factor(px, s.P)), 1.0);
}
#endif
