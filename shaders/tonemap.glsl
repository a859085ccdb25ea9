// tonemap.glsl — the tone mappers, shared by the final pass (tonemap.frag) and the fused
// frame (lighting.frag with FUSED 1). Each operator is mirrored, function for function, in
// src/reference/tonemap.rs.

// CONSTANTS_COMPILED_IN (the fused and forward programs of a frame that repeats: lighting.rs,
// `compiled_in`): the frame's values written in as constants, not read as uniforms.
#ifdef CONSTANTS_COMPILED_IN
const float u_exposure = C_EXPOSURE;
const float u_white = C_WHITE;
const float u_inv_gamma = C_INV_GAMMA;
#else
uniform float u_exposure;
uniform float u_white;     // Reinhard's white point
uniform float u_inv_gamma; // 1/gamma, with GAMMA_POWER 1
#endif

// The operator, compiled in (one program each: as a uniform, llvmpipe ran all of them at every
// pixel): 0 paper, 1 reinhard, 2 aces, 3 pbr-neutral, 4 agx, 5 linear.
#ifndef OPERATOR
#define OPERATOR 0
#endif

// Reinhard et al. 2002, eq. 4, per channel.
vec3 reinhard(vec3 x) {
    return x * (1.0 + x / (u_white * u_white)) / (1.0 + x);
}

// Narkowicz 2015: a fit of the ACES filmic curve.
vec3 aces(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral (KhronosGroup/ToneMapping).
vec3 pbr_neutral(vec3 c) {
    const float start_compression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < start_compression) return c;
    const float d = 1.0 - start_compression;
    float new_peak = 1.0 - d * d / (peak + d - start_compression);
    c *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3(new_peak), g);
}

// AgX (Troy Sobotka), Benjamin Wrensch's minimal form: inset, log2 encoding, the sigmoid's
// polynomial fit, outset, then the 2.2 power that the display encoding undoes.
vec3 agx_contrast(vec3 x) {
    vec3 x2 = x * x;
    vec3 x4 = x2 * x2;
    return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2
         + 0.1191 * x - 0.00232;
}

vec3 agx(vec3 x) {
    const mat3 inset = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051,
                            0.0784335999999992, 0.878468636469772, 0.0784336,
                            0.0792237451477643, 0.0791661274605434, 0.879142973793104);
    const mat3 outset = mat3(1.19687900512017, -0.0528968517574562, -0.0529716355144438,
                             -0.0980208811401368, 1.15190312990417, -0.0980434501171241,
                             -0.0990297440797205, -0.0989611768448433, 1.15107367264116);
    const float min_ev = -12.47393;
    const float max_ev = 4.026069;
    vec3 ev = clamp(log2(max(inset * x, vec3(1e-30))), min_ev, max_ev);
    vec3 encoded = outset * agx_contrast((ev - min_ev) / (max_ev - min_ev));
    return min(pow(max(encoded, 0.0), vec3(2.2)), vec3(1.0));
}

vec3 tone_map(vec3 x) {
    x = max(x, 0.0);
#if OPERATOR == 1
    return reinhard(x);
#elif OPERATOR == 2
    return aces(x);
#elif OPERATOR == 3
    return pbr_neutral(x);
#elif OPERATOR == 4
    return agx(x);
#elif OPERATOR == 5
    return x;
#else
    return vec3(1.0) - exp(-x);
#endif
}

// Linear radiance L to a display value in 0..1 before the gamma: exposure, then the operator.
vec3 tone_mapped(vec3 L) {
    return clamp(tone_map(L * u_exposure), 0.0, 1.0);
}

// A display value as the draw writes it (compiled in): GAMMA_POWER 1 raised to 1/gamma; 0 as
// it is — an sRGB target encodes it itself (GL_FRAMEBUFFER_SRGB), or samples that a resolve
// averages hold it before the gamma. llvmpipe runs pow(c, 1.0) as exp2(log2 c) like any other
// power (docs/performance.md, "The gamma and the resolve's samples compiled in").
#ifndef GAMMA_POWER
#define GAMMA_POWER 1
#endif

vec3 gamma_encoded(vec3 c) {
#if GAMMA_POWER
    return pow(c, vec3(u_inv_gamma));
#else
    return c;
#endif
}
