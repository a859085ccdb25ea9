// ssao_sample.glsl — the SSAO pass's result read at full resolution, for the passes it
// darkens (the ambient term and the environment's light). Compiled in or out (`SSAO` 1 or 0,
// one program each): as a uniform switch, llvmpipe ran the upsampling at every pixel even with
// SSAO off (docs/performance.md).

#ifndef SSAO
#define SSAO 0
#endif
uniform sampler2D u_ssao;     // the SSAO pass's result at half resolution: (ao, view depth)
uniform float u_ssao_radius;  // its radius: depths this far apart are different surfaces
uniform mat4 u_view;          // world → view, for this pixel's view depth

// The SSAO pass's half-resolution result at full-resolution pixel px, whose surface is at view
// depth z. Inside a surface the hardware's bilinear filter of (ao, depth) is the answer: when
// the filtered depth is z, the four texels were all of this surface. Near an edge, the 2x2
// nearest values with bilinear weights times depth similarity, so an edge does not bleed into
// the surface behind it (or the nearest in depth, when none is similar).
float ssao_at(ivec2 px, float z) {
    ivec2 size = textureSize(u_ssao, 0);
    vec2 f = (vec2(px) + 0.5) * 0.5;
    vec2 smooth_ao = texture(u_ssao, f / vec2(size)).rg;
    float similar = 0.5 * u_ssao_radius;
    if (abs(smooth_ao.y - z) < 0.1 * similar) return smooth_ao.x;
    ivec2 base = ivec2(floor(f - 0.5));
    vec2 w = f - 0.5 - vec2(base);
    float sum = 0.0, weight = 0.0, nearest = 1.0, best = 1e30;
    for (int y = 0; y < 2; y++) {
        for (int x = 0; x < 2; x++) {
            vec2 o = texelFetch(u_ssao, clamp(base + ivec2(x, y), ivec2(0), size - 1), 0).rg;
            float wb = (x == 1 ? w.x : 1.0 - w.x) * (y == 1 ? w.y : 1.0 - w.y);
            if (o.y >= 0.0 && abs(o.y - z) < similar) {
                sum += wb * o.x;
                weight += wb;
            }
            if (o.y >= 0.0 && abs(o.y - z) < best) {
                best = abs(o.y - z);
                nearest = o.x;
            }
        }
    }
    return weight > 1e-4 ? sum / weight : nearest;
}

// The SSAO factor of the surface at world position P seen at pixel px: 1 without SSAO.
float ssao_factor(ivec2 px, vec3 P) {
#if SSAO
    return ssao_at(px, -(u_view * vec4(P, 1.0)).z);
#else
    return 1.0;
#endif
}
