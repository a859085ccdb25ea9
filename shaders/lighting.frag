#version 330 core
// lighting.frag — the lights' contribution, added (ONE, ONE) into the luminance buffer.
//
// The paper's frame compiles this with MAX_LIGHTS 1 and draws it once per light, after that
// light's shadow pass: it reads the paper's six textures — G-buffer layers a and b, albedo,
// metalness, roughness — and the light's one shadow map. The single-pass mode (beyond the
// paper) compiles it with MAX_LIGHTS 32 and loops over up to 32 lights whose 2D maps are layers
// of one array, reading the G-buffer and the maps once for all of them. Same functions, so the
// same luminance within float error.

#include "gbuffer.glsl"
#include "brdf.glsl"
#include "lights.glsl"
#include "shadows.glsl"

// The fused frame (FUSED 1, beyond the paper; frame/mod.rs says when): the ambient term as
// ambient.frag computes it (and the environment's light, below), plus this pass's lights,
// tone-mapped and gamma-encoded as tonemap.frag does, written straight into the 8-bit target —
// the luminance buffer, the ambient, environment and tone-map passes skipped, the same bytes.
#ifndef FUSED
#define FUSED 0
#endif
#if FUSED
#include "ssao_sample.glsl"
#include "tonemap.glsl"
#ifdef CONSTANTS_COMPILED_IN
const vec3 u_ambient = C_AMBIENT;
#else
uniform vec3 u_ambient;
#endif
#endif

// With an environment (ENVIRONMENT 1 without a sun, 2 with one; the fused and forward frames
// only): its light on the surface, environment.glsl's, as the environment pass adds it.
#ifndef ENVIRONMENT
#define ENVIRONMENT 0
#endif
#if ENVIRONMENT
#define SUN (ENVIRONMENT == 2)
#include "environment.glsl"
#endif

// The forward frame (FORWARD 1, with FUSED 1; beyond the paper): the fused frame drawn with
// each object's own triangles (gbuffer.vert) instead of a fullscreen pass over the G-buffer,
// which is then not drawn at all — the surface from the interpolated attributes, the normal
// map applied as the G-buffer pass applies it, the maps sampled at the fragment's uv.
#ifndef FORWARD
#define FORWARD 0
#endif
#ifndef COVERAGE
#define COVERAGE 1
#endif
// Into a multisampled target on llvmpipe (MULTISAMPLED 1): a discard that never happens (no
// fragment lies past the far plane), for what its presence makes llvmpipe do. Drawn with
// stencil writes, a shader that may discard has its depth tested after it, and then llvmpipe
// (Mesa 22.3) skips each group of eight pixels that no sample of the triangle covers before
// the shader runs. With the depth tested before the shader and multisampling on, it skips
// none: every group of every 4x4 block the triangle touches ran the whole shader
// (docs/performance.md, "Empty groups skipped"). What it gives up, the depth test's skipping
// of hidden groups, llvmpipe does not do when multisampling either; a GPU's early test would,
// so other devices compile MULTISAMPLED 0.
#ifndef MULTISAMPLED
#define MULTISAMPLED 0
#endif
#if FORWARD
#include "coverage.glsl"
in vec3 v_position;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
in vec4 v_color;
#endif

uniform sampler2DArrayShadow u_shadow_maps; // 2D maps, one layer per light
uniform samplerCubeShadow u_shadow_cube;    // a point light's cube map (per-light passes only)
uniform int u_light_count;
uniform int u_filter_taps;                  // 1: one hardware comparison; more: a Poisson disk
uniform vec3 u_camera_position;
// The object's own Blinn-Phong parameters where given (w = 1), else converted from its maps.
uniform vec4 u_phong_diffuse;
uniform vec4 u_phong_specular;
uniform float u_phong_shininess;            // < 0: converted

out vec4 o_luminance;

// Compiled in, one program each (a uniform would make llvmpipe run both sides everywhere):
// SHADING 0 the paper's PBR, 1 Blinn-Phong (the comparison); the shadow lookup by
// SHADOW_LOOKUP (shadows.glsl).
#ifndef SHADING
#define SHADING 0
#endif

// The BRDF term views (`--view brdf-d` ...) compile this file with TERM_VIEW 1 and MAX_LIGHTS 1:
// instead of the light's radiance, one factor of brdf_terms for it, unshadowed: 1 D, 2 G,
// 3 F, 4 kD, 5 diffuse (kD albedo / pi), 6 specular (D G F / (4 NoV NoL)), 7 NoL.
#ifndef TERM_VIEW
#define TERM_VIEW 0
#endif
uniform int u_term;

float shadow_visibility(Light l, vec3 P, vec3 N, vec3 L, mat2 rot) {
    int mode = int(l.shadow.x);
    P = normal_offset(l.cube.w, mode, l.shadow_vp, l.position_kind.xyz, P, N, L);
#if CUBE_SHADOWS
    if (mode == 2) {
        return visibility_cube(u_shadow_cube, l.position_kind.xyz, l.cube.x, l.cube.y, P,
                               u_filter_taps, l.shadow.z, rot);
    }
#else
    if (mode == 1) {
        return visibility_map(u_shadow_maps, l.shadow.y, l.shadow_vp, P, u_filter_taps,
                              l.shadow.z, rot);
    }
#endif
    return 1.0;
}

// This object's Blinn-Phong parameters: its own where the scene gives them, else converted.
PhongParams object_phong(SurfaceMaterial m) {
    PhongParams p = phong_params(m.albedo, m.metalness, m.roughness);
    if (u_phong_diffuse.w > 0.5) p.diffuse = u_phong_diffuse.rgb;
    if (u_phong_specular.w > 0.5) p.specular = u_phong_specular.rgb;
    if (u_phong_shininess >= 0.0) p.shininess = u_phong_shininess;
    return p;
}

// One light's part of the sum at the surface: its radiance through the BRDF, shadowed.
vec3 light_term(Light l, Surface s, SurfaceMaterial m, vec3 V, mat2 rot) {
    vec3 L;
    vec3 radiance = light_radiance(l, s.P, L);
#if SHADING == 1
    vec3 Lo = blinn_phong(s.N, V, L, object_phong(m)) * radiance;
#else
    vec3 Lo = surface_shading(s.N, V, L, m.albedo, m.metalness, m.roughness) * radiance;
#endif
    return Lo * shadow_visibility(l, s.P, s.N, L, rot);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
#if FORWARD
#if COVERAGE
    cut_by_coverage(v_uv, v_color.a); // alpha-tested objects only: a discard tests depth late
#endif
#if MULTISAMPLED
    if (gl_FragCoord.z > 2.0) discard;
#endif
    Surface s;
    s.covered = true;
    s.P = v_position;
    s.N = normalize(mapped_normal(v_normal, v_tangent, v_uv)); // as read_surface gives it
    s.uv = v_uv;
    SurfaceMaterial m = material_at(v_uv, dFdx(v_uv), dFdy(v_uv));
    m.albedo *= v_color.rgb; // as the material layer has it (white without vertex colours)
#else
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px); // once, for every light of this pass
#endif
    vec3 V = normalize(u_camera_position - s.P);
    mat2 rot = disk_rotation();

#if TERM_VIEW
    vec3 L_term;
    light_radiance(u_lights[0], s.P, L_term);
    BrdfTerms t = brdf_terms(s.N, V, L_term, m.albedo, m.metalness, m.roughness);
    vec3 term = u_term == 1 ? vec3(t.D) : u_term == 2 ? vec3(t.G) : u_term == 3 ? t.F
              : u_term == 4 ? t.kD : u_term == 5 ? t.diffuse : u_term == 6 ? t.specular
              : vec3(t.NoL);
    o_luminance = vec4(term, 1.0);
    return;
#endif
#ifdef LIGHTS_COMPILED_IN
    // The lights written into the program as constants, once they repeat from one frame to
    // the next (lighting.rs, `compiled_in`): the sum of light_term over them, written out.
    // llvmpipe reads a uniform in a fragment shader lane by lane, each component of each
    // light at every pixel; a constant costs nothing (docs/performance.md).
    vec3 sum = LIGHTS_COMPILED_IN;
#else
    vec3 sum = vec3(0.0);
    for (int i = 0; i < min(u_light_count, MAX_LIGHTS); i++) {
        sum += light_term(u_lights[i], s, m, V, rot);
    }
#endif
#if FUSED
    vec3 ambient = u_ambient * m.albedo * m.occlusion * ssao_factor(px, s.P); // ambient.frag's
#if ENVIRONMENT
    // Added in the order the separate passes blend them: ambient, environment, the lights.
    ambient += environment_light(s, m, V, m.occlusion * ssao_factor(px, s.P));
#endif
    vec3 c = tone_mapped(ambient + sum);
    o_luminance = vec4(gamma_encoded(c), 1.0);
#else
    o_luminance = vec4(sum, 1.0);
#endif
}
