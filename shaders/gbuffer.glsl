// gbuffer.glsl — the G-buffer's layout, written and read back in this one file: the one
// interface between the G-buffer pass (the encode_ functions) and every fullscreen pass after
// it (ambient, SSAO, lighting, the teaching views: read_surface, read_material).
//
// The paper's layout (two RGBA32F layers):
//   layer a = (position.xyz, normal.x)      layer b = (normal.y, normal.z, uv)
// and the material layer (beyond the paper; the G-buffer pass sampled the maps already):
//   layer a = (position.xyz, normal.x)      layer b = (normal.y, normal.z, roughness, metalness)
//   layer c = (albedo, occlusion)
// The background (no object) holds zeros: a zero normal.

uniform sampler2D u_layer_a;
uniform sampler2D u_layer_b;
uniform sampler2D u_layer_c;

#include "material.glsl"
uniform bool u_material_layer;

// The object's maps, bound per object (the paper's layout only), each times its factor: 1 for
// an image, the value for a constant (whose map is white: render/textures.rs says why).
uniform sampler2D u_albedo;    // linear (decoded from sRGB when loaded)
uniform sampler2D u_metalness; // first channel
uniform sampler2D u_roughness; // first channel
uniform sampler2D u_occlusion; // first channel, linear: scales ambient (and environment) light
uniform vec3 u_albedo_factor;
uniform float u_metalness_factor;
uniform float u_roughness_factor;
uniform float u_occlusion_factor;

// MATERIAL (beyond the paper): where a draw's material comes from, compiled in for the frame's
// draws (a uniform choice makes llvmpipe run every way at every pixel): 0 the factors alone —
// objects without image maps or a normal map, whose maps are white and whose factors are the
// material: the same values (1 × factor), without the five samples a pixel that llvmpipe spent
// most of a forward frame of constant materials on (docs/performance.md, "Constant
// materials") —, 1 the object's maps through the uv (the paper's layout), 2 the material layer.
// Left undefined (the teaching views, the bench's floor), `u_material_layer` chooses 1 or 2.
// SCALAR_MAPS (the forward frame's; 3, both, elsewhere): which of the scalar maps are images
// — 1 metalness and roughness, 2 occlusion —, the others constants, not sampled: 1 × factor.
#ifndef SCALAR_MAPS
#define SCALAR_MAPS 3
#endif
#if defined(MATERIAL) && MATERIAL == 0
#define FACTORS_ONLY 1
#else
#define FACTORS_ONLY 0
#endif

// Writing it (the G-buffer pass), N the unit normal with the normal map applied.
vec4 encode_layer_a(vec3 P, vec3 N) { return vec4(P, N.x); }
vec4 encode_layer_b(vec3 N, vec2 uv) { return vec4(N.y, N.z, uv); }
vec4 encode_layer_b_material(vec3 N, float roughness, float metalness) {
    return vec4(N.y, N.z, roughness, metalness);
}
vec4 encode_layer_c(vec3 albedo, float occlusion) { return vec4(albedo, occlusion); }

// Where and which way the surface seen at a pixel is.
struct Surface {
    bool covered; // false on the background
    vec3 P;       // world position
    vec3 N;       // unit world normal, normal map applied
    vec2 uv;      // texture coordinates (the paper's layout only)
};

// What it is made of.
struct SurfaceMaterial {
    vec3 albedo;
    float metalness;
    float roughness;
    float occlusion;
};

Surface read_surface(ivec2 px) {
    vec4 a = texelFetch(u_layer_a, px, 0);
    vec4 b = texelFetch(u_layer_b, px, 0);
    Surface s;
    vec3 n = vec3(a.w, b.x, b.y);
    s.covered = dot(n, n) > 0.0;
    s.N = s.covered ? normalize(n) : vec3(0.0, 0.0, 1.0);
    s.P = a.xyz;
    s.uv = b.zw;
    return s;
}

// The object's bound maps at `uv`, the mip level from the uv's change per pixel (dx, dy).
SurfaceMaterial material_at(vec2 uv, vec2 dx, vec2 dy) {
    SurfaceMaterial m;
#if FACTORS_ONLY
    m.albedo = u_albedo_factor;
    m.metalness = u_metalness_factor;
    m.roughness = u_roughness_factor;
    m.occlusion = u_occlusion_factor;
    return m;
#endif
    m.albedo = sample_material(u_albedo, uv, dx, dy).rgb * u_albedo_factor;
#if SCALAR_MAPS & 1
    m.metalness = sample_material(u_metalness, uv, dx, dy).r * u_metalness_factor;
    m.roughness = sample_material(u_roughness, uv, dx, dy).r * u_roughness_factor;
#else
    m.metalness = u_metalness_factor; // constants: 1 (their white maps) x the factor
    m.roughness = u_roughness_factor;
#endif
#if SCALAR_MAPS & 2
    m.occlusion = sample_material(u_occlusion, uv, dx, dy).r * u_occlusion_factor;
#else
    m.occlusion = u_occlusion_factor;
#endif
    return m;
}

// Writing it: the shading normal of a fragment of the object's own triangles (the G-buffer
// pass, the forward frame) — the interpolated `normal`, turned to the camera's side, with the
// normal map applied in the interpolated tangent frame.
uniform sampler2D u_normal_map; // tangent space, OpenGL convention (+Y = towards growing v)
uniform float u_normal_strength; // 1 with a map; 0: the flat normal (the map is white)
vec3 mapped_normal(vec3 normal, vec4 tangent, vec2 uv) {
    vec3 N = normalize(normal);
    // Seen from behind (open or double-sided meshes), shade the side that faces the camera.
    if (!gl_FrontFacing) N = -N;
#if FACTORS_ONLY
    return N; // the flat normal, as a strength of 0 gives it
#endif
    // Re-orthogonalise the interpolated tangent (Gram-Schmidt) and rebuild the bitangent.
    vec3 T = normalize(tangent.xyz - N * dot(N, tangent.xyz));
    vec3 B = cross(N, T) * tangent.w;
    vec3 m = texture(u_normal_map, uv).xyz * 2.0 - 1.0;
    if (u_normal_strength < 0.5) m = vec3(0.0, 0.0, 1.0);
    vec3 n = normalize(mat3(T, B, N) * m);
    if (any(isnan(n))) n = N; // a degenerate tangent frame: fall back to the surface normal
    return n;
}

SurfaceMaterial read_material(Surface s, ivec2 px) {
    SurfaceMaterial m;
#if FACTORS_ONLY
    return material_at(s.uv, vec2(0.0), vec2(0.0)); // the factors: nothing to sample
    const bool layer = false;
#elif defined(MATERIAL)
    const bool layer = MATERIAL == 2;
#else
    bool layer = u_material_layer;
#endif
    if (layer) {
        vec4 b = texelFetch(u_layer_b, px, 0);
        vec4 c = texelFetch(u_layer_c, px, 0);
        m.albedo = c.rgb;
        m.occlusion = c.a;
        m.roughness = b.z;
        m.metalness = b.w;
    } else {
        vec2 dx = uv_step(u_layer_b, px, ivec2(1, 0), s.uv);
        vec2 dy = uv_step(u_layer_b, px, ivec2(0, 1), s.uv);
        m = material_at(s.uv, dx, dy);
    }
    return m;
}
