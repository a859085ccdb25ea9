// environment.glsl — the light of an environment on a surface and the environment seen
// behind the objects, shared by the environment pass (environment.frag, stage 0) and the fused
// and forward frames (lighting.frag with ENVIRONMENT 1), so both compute the same radiance:
//   diffuse  = (1 - S) (1 - metalness) * albedo / pi * E(n)     E from the irradiance map
//   specular = prefiltered(r, roughness) * S,  S = F0 * A + B   (the split sum, Karis 2013)
// times the AO, where r leans from reflect(-v, n) towards n and A, B are the split-sum table
// of the paper's own specular BRDF; environment.frag's header says how each map is made.

#include "brdf.glsl"
#include "gbuffer.glsl"

// The map's uv of direction d: the centre column is -Z, u grows towards +X, the top row is +Y.
vec2 direction_to_uv(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y, -1.0, 1.0)) / PI);
}

uniform sampler2D u_prefiltered;      // mip level j at alpha u_first_alpha * 2^j
uniform sampler2D u_lut;              // (A, B) by (n.v, roughness)
uniform sampler2D u_map;              // the map itself (level 0 of its chain)
uniform sampler2D u_irradiance;       // E(n), the map convolved with the cosine
#ifndef SUN
#define SUN 1
#endif
// SUN 0 (compiled in): no sun (llvmpipe would run the sun's code at every pixel otherwise).
// With CONSTANTS_COMPILED_IN (tonemap.glsl) these are constants of the frame's values.
#ifdef CONSTANTS_COMPILED_IN
const float u_first_alpha = C_FIRST_ALPHA;
const float u_last_level = C_LAST_LEVEL;
const float u_intensity = C_INTENSITY;
const vec2 u_unrotation = C_UNROTATION;
const bool u_specular_occlusion = C_SPECULAR_OCCLUSION;
const bool u_energy_compensation = C_ENERGY_COMPENSATION;
const vec3 u_sun_direction = C_SUN_DIRECTION;
const vec3 u_sun_irradiance = C_SUN_IRRADIANCE;
const float u_sun_radius = C_SUN_RADIUS;
#else
uniform float u_first_alpha;          // the first prefiltered level's
uniform float u_last_level;
uniform float u_intensity;            // times the power of two the maps were divided by
uniform vec2 u_unrotation;            // cos, sin of minus the rotation (radians about +Y,
                                      // counter-clockwise from above), from the CPU
uniform bool u_specular_occlusion;
uniform bool u_energy_compensation;
uniform vec3 u_sun_direction;         // world, unit
uniform vec3 u_sun_irradiance;        // in the maps' units; 0 without a sun
uniform float u_sun_radius;           // radians
#endif

// World direction into the environment's frame (undoes the rotation), then the map's uv.
vec2 env_uv(vec3 d) {
    float c = u_unrotation.x, s = u_unrotation.y;
    return direction_to_uv(vec3(c * d.x + s * d.z, d.y, -s * d.x + c * d.z));
}

// E(n), in the environment's frame like every other lookup.
vec3 irradiance(vec3 n) {
    return textureLod(u_irradiance, env_uv(n), 0.0).rgb;
}

// The prefiltered radiance towards r at a roughness: the chain at lod log2(alpha / alpha_0)
// (trilinear between the two levels around it); below the first level's alpha, the map itself
// mixed with that level by alpha / alpha_0. Explicit lods: no seam where u wraps.
// SHARP 0 (compiled in, for a background whose one roughness is past the first level's):
// the chain alone, what the mix gives there, without reading the map.
#ifndef SHARP
#define SHARP 1
#endif
vec3 prefiltered(vec3 r, float roughness) {
    vec2 uv = env_uv(r);
    float alpha = roughness * roughness;
    float lod = log2(alpha / u_first_alpha);
    vec3 blurred = textureLod(u_prefiltered, uv, clamp(lod, 0.0, u_last_level)).rgb;
#if SHARP
    vec3 sharp = textureLod(u_map, uv, 0.0).rgb;
    return lod < 0.0 ? mix(sharp, blurred, alpha / u_first_alpha) : blurred;
#else
    return blurred;
#endif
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

// The environment's light leaving surface s (material m) towards V, the AO `ao` darkening
// its diffuse part and (or, with specular occlusion, through it) its specular part; in the
// scene's units (u_intensity applied).
vec3 environment_light(Surface s, SurfaceMaterial m, vec3 V, float ao) {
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
    float so = u_specular_occlusion ? specular_occlusion(NoV, ao, roughness) : ao;
    vec3 sun_diffuse, sun_specular;
    sun_light(s, m, V, sun_diffuse, sun_specular);
    diffuse += sun_diffuse;
    specular += sun_specular;
    return (diffuse * ao + specular * so) * u_intensity;
}

// The background seen through pixel `frag` of a `viewport`-sized target, whose view ray at
// ndc (x, y) — the far plane's point there minus the near plane's — is rays[2] + x rays[0] +
// y rays[1] (`view_rays` in src/render/shared/rays.rs: exact, both planes' points being affine
// in ndc; two inverse view-projections a pixel cost llvmpipe 2.6% of the viewer look's frame):
// the map (level < 0, with the sun's disc) or its prefiltered level at that roughness; in the
// scene's units. With SHARP 0 the level is a roughness past the first level's, and only the
// chain is read.
vec3 environment_background(vec2 frag, vec2 viewport, vec3 rays[3], float level) {
    vec2 ndc = frag / viewport * 2.0 - 1.0;
    vec3 d = normalize(rays[2] + ndc.x * rays[0] + ndc.y * rays[1]);
#if SHARP
    vec3 map = level < 0.0 ? textureLod(u_map, env_uv(d), 0.0).rgb + sun_disc(d)
                           : prefiltered(d, level);
#else
    // Past the first level's roughness (level >= 0): llvmpipe would read the sharp map and
    // the sun's disc at every pixel for the other side of the choice, unused.
    vec3 map = prefiltered(d, level);
#endif
    return map * u_intensity;
}
