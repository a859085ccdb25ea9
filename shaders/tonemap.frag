#version 330 core
// tonemap.frag — the final pass: HDR luminance to display values.
//   exposure:     x = L * exposure
//   tone mapping: the paper's c = 1 - exp(-x) (OPERATOR 0), or another (tonemap.glsl)
//   gamma:        c^(1/gamma) (GAMMA_POWER 1), or, with an sRGB target, the exact sRGB curve
//                 applied by the hardware (GL_FRAMEBUFFER_SRGB; GAMMA_POWER 0).
// Each operator is mirrored, function for function, in src/reference/tonemap.rs.

// The supersampled fused frame's resolve (RESOLVE 1): its k x k samples hold display values
// already (each tone-mapped by the fused draw); averaged and gamma-encoded here. RESOLVE 2:
// the multisampled one's, SAMPLES samples a pixel of a multisampled texture (compiled in, so
// the loop is unrolled: llvmpipe fetched at a uniform's count per pixel; 8-bit sRGB samples
// are decoded to linear by the fetch).
#ifndef RESOLVE
#define RESOLVE 0
#endif
#if RESOLVE == 2
uniform sampler2DMS u_luminance;
#else
uniform sampler2D u_luminance;
#endif
uniform int u_samples;     // supersampling: k x k luminance texels per output pixel (1: none)

out vec4 o_color;

#include "tonemap.glsl"

void main() {
#if RESOLVE == 2
    vec3 c = vec3(0.0);
    for (int i = 0; i < SAMPLES; ++i) {
        c += texelFetch(u_luminance, ivec2(gl_FragCoord.xy), i).rgb;
    }
    c /= float(SAMPLES);
    o_color = vec4(gamma_encoded(c), 1.0);
#else
    // Each sample tone-mapped, then averaged: the box filter works on display values, so one
    // very bright sample cannot whiten its whole pixel.
    ivec2 base = ivec2(gl_FragCoord.xy) * u_samples;
    vec3 c = vec3(0.0);
    for (int j = 0; j < u_samples; ++j) {
        for (int i = 0; i < u_samples; ++i) {
            vec3 L = texelFetch(u_luminance, base + ivec2(i, j), 0).rgb;
#if RESOLVE
            c += L;
#else
            c += tone_mapped(L);
#endif
        }
    }
    c /= float(u_samples * u_samples);
    o_color = vec4(gamma_encoded(c), 1.0);
#endif
}
