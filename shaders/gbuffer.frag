#version 330 core
// gbuffer.frag — the G-buffer pass: world position, normal (with the normal map applied), uv.
//   layer a = (position.xyz, normal.x)
//   layer b = (normal.y, normal.z, uv.x, uv.y)
// gbuffer.glsl reads them back, for every pass after this one.
// Applying the normal map here spares the lighting passes the tangent frame (paper, §5).

in vec3 v_position;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;
in vec4 v_color; // vertex colour: multiplies albedo (material layer) and coverage

// The material-layer variant (beyond the paper): the maps are sampled here, once per pixel, and
//   layer b = (normal.y, normal.z, roughness, metalness), layer c = (albedo, occlusion),
// so the lighting passes read layers a, b, c and the shadow map: four textures instead of six.
// Compiled twice: with MATERIAL_LAYER 1 for this variant, 0 (the paper's) otherwise.
#ifndef MATERIAL_LAYER
#define MATERIAL_LAYER 0
#endif
// The layout, written by the encode_ functions beside the ones that read it back, the
// object's maps (u_albedo, u_metalness, u_roughness, u_occlusion) and its normal map
// (mapped_normal).
#include "gbuffer.glsl"
// Alpha testing (glTF alphaMode MASK): COVERAGE 0 for opaque objects, a program that cannot
// discard, whose depth test llvmpipe then runs before the shader (render/gbuffer.rs).
#include "coverage.glsl"
#ifndef COVERAGE
#define COVERAGE 1
#endif

layout(location = 0) out vec4 o_layer_a;
layout(location = 1) out vec4 o_layer_b;
// The data pass (render/data.rs) draws this file with IDS 1, the paper's layout, into its own
// targets at the image's size: the object's index + 1 beside the two layers.
#ifndef IDS
#define IDS 0
#endif
#if IDS
layout(location = 2) out uint o_id;
uniform uint u_id;
#else
layout(location = 2) out vec4 o_layer_c;
#endif

void main() {
#if COVERAGE
    cut_by_coverage(v_uv, v_color.a);
#endif
    vec3 n = mapped_normal(v_normal, v_tangent, v_uv); // the flat normal with MATERIAL 0
    o_layer_a = encode_layer_a(v_position, n);
#if MATERIAL_LAYER
    // The maps' samples times their factors; with MATERIAL 0 (white maps) the factors alone.
#if FACTORS_ONLY
    vec4 rmao = vec4(u_roughness_factor, u_metalness_factor, 0.0, u_occlusion_factor);
    vec3 albedo = u_albedo_factor;
#else
    vec4 rmao = vec4(texture(u_roughness, v_uv).r * u_roughness_factor,
                     texture(u_metalness, v_uv).r * u_metalness_factor, 0.0,
                     texture(u_occlusion, v_uv).r * u_occlusion_factor);
    vec3 albedo = texture(u_albedo, v_uv).rgb * u_albedo_factor;
#endif
    o_layer_b = encode_layer_b_material(n, rmao.x, rmao.y);
    // Vertex colours reach the lighting passes only through this layer: a scene with them
    // is drawn with it (frame/mod.rs).
    o_layer_c = encode_layer_c(albedo * v_color.rgb, rmao.w);
#else
    o_layer_b = encode_layer_b(n, v_uv);
#endif
#if IDS
    o_id = u_id;
#endif
}
