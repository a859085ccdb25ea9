#version 330 core
// ssao.frag — screen-space ambient occlusion (beyond the paper; its first future work).
//
// Method: the normal-oriented hemisphere of Crytek's SSAO as refined by LearnOpenGL
// ("SSAO", J. de Vries, learnopengl.com/Advanced-Lighting/SSAO): samples in a hemisphere of
// `radius` (world units) around the surface normal; a sample counts as occluded when the
// surface the camera sees in its direction is nearer to the eye than the sample, weighted by a
// range check so distant foreground objects do not darken the background. Beyond the
// original: the occluding surface must also lie above P's tangent plane (by `bias`), as in
// horizon-based methods, so flat ground never occludes itself even at grazing angles (the
// classic SSAO defect, from comparing depths across a pixel); samples that leave the screen or
// land on the background count as unoccluded (no dark halo at the edges); and the noise is a
// fixed 4x4 pattern of rotations (deterministic: the same frame twice is the same bytes).
// See docs/frame.md.
//
// Two stages, one program each (STAGE 0, 1), both at half resolution:
//   0 occlusion at half resolution: (ao, view depth), (1, -1) on the background. The samples
//     read the G-buffer's depth buffer (4 bytes a texel), not its positions (16).
//   1 a depth-aware 4x4 box blur at half resolution (the size of the noise pattern), separable:
//     4 taps across, then 4 down; neighbours at another depth (another surface) are left out
// The ambient pass upsamples the result where it uses it (ambient.frag), at no extra pass.

#ifndef STAGE
#define STAGE 0
#endif

#include "gbuffer.glsl"

#define MAX_SAMPLES 64

uniform int u_samples;
uniform vec3 u_kernel[MAX_SAMPLES]; // unit hemisphere (z up), denser near the centre
uniform float u_radius;             // world units
uniform float u_bias;               // world units
uniform float u_intensity;          // ao = (1 - occluded fraction)^intensity
uniform vec2 u_proj;                // the projection's x and y scales (view → NDC)
uniform vec2 u_viewport;            // full resolution
uniform sampler2D u_half;           // stage 1: the previous stage's (ao, view depth)
uniform sampler2D u_depth;          // stage 0: the G-buffer's depth buffer
uniform vec2 u_near_far;            // the camera's planes, to linearise it
uniform ivec2 u_step;               // stage 1: (1, 0) across, (0, 1) down
uniform mat4 u_view;                // world → view

out vec4 o_ao;

// The view depth (distance along the view axis) stored in the depth buffer at px; < 0 on the
// background (depth 1).
float view_depth_at(ivec2 px) {
    float d = texelFetch(u_depth, px, 0).r;
    if (d >= 1.0) return -1.0;
    float n = u_near_far.x, f = u_near_far.y;
    return 2.0 * n * f / (f + n - (d * 2.0 - 1.0) * (f - n));
}

float view_depth(vec3 P) {
    return -(u_view * vec4(P, 1.0)).z;
}

// Whether two view depths are of one surface, within `radius` of each other.
bool same_surface(float a, float b) {
    return a >= 0.0 && b >= 0.0 && abs(a - b) < 0.5 * u_radius;
}

#if STAGE == 0
// The rotation of the sample kernel about the normal at a pixel: 16 angles in a 4x4 tile.
float noise_angle(ivec2 q) {
    int i = (q.x & 3) + 4 * (q.y & 3);
    // A fixed permutation of 0..15, so that neighbouring pixels differ by large angles.
    const int ORDER[16] = int[](0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5);
    return 6.2831853 * float(ORDER[i]) / 16.0;
}

vec2 occlusion(ivec2 q) {
    ivec2 px = min(q * 2, ivec2(u_viewport) - 1);
    Surface s = read_surface(px);
    if (!s.covered) return vec2(1.0, -1.0);
    // Everything in view space: P, N, and the kernel's frame around N.
    vec3 P = (u_view * vec4(s.P, 1.0)).xyz;
    vec3 N = normalize(mat3(u_view) * s.N);
    vec3 helper = abs(N.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t0 = normalize(cross(helper, N));
    vec3 b0 = cross(N, t0);
    float a = noise_angle(q);
    vec3 T = cos(a) * t0 + sin(a) * b0;
    vec3 B = cross(N, T);
    float occluded = 0.0;
    int n = clamp(u_samples, 1, MAX_SAMPLES);
    for (int i = 0; i < n; i++) {
        vec3 k = u_kernel[i];
        vec3 S = P + (T * k.x + B * k.y + N * k.z) * u_radius;
        if (S.z >= 0.0) continue; // behind the eye
        vec2 ndc = u_proj * S.xy / -S.z;
        if (any(greaterThan(abs(ndc), vec2(1.0)))) continue; // off screen: no information
        ivec2 o = ivec2(min((ndc * 0.5 + 0.5) * u_viewport, u_viewport - 1.0));
        float zO = view_depth_at(o);
        if (zO < 0.0) continue; // the background occludes nothing
        // The surface the camera sees at o (at its pixel centre), in view space.
        vec2 ndc_o = (vec2(o) + 0.5) / u_viewport * 2.0 - 1.0;
        vec3 O = vec3(ndc_o * zO / u_proj, -zO);
        // It occludes when it is in front of the sample and above P's tangent plane (by
        // `bias`): a flat surface never occludes itself, however it is seen. Range check: a
        // surface farther from P than the radius (another object in front) does not count;
        // its weight falls from 1 at half the radius to 0 at the radius.
        if (zO < -S.z && dot(O - P, N) > u_bias) {
            occluded += 1.0 - smoothstep(0.5 * u_radius, u_radius, length(O - P));
        }
    }
    float ao = pow(clamp(1.0 - occluded / float(n), 0.0, 1.0), u_intensity);
    return vec2(ao, -P.z);
}
#endif

#if STAGE == 1
vec2 blurred(ivec2 q) {
    vec2 c = texelFetch(u_half, q, 0).rg;
    if (c.y < 0.0) return c;
    ivec2 size = textureSize(u_half, 0);
    float sum = 0.0, weight = 0.0;
    for (int i = -2; i < 2; i++) {
        vec2 o = texelFetch(u_half, clamp(q + u_step * i, ivec2(0), size - 1), 0).rg;
        if (same_surface(o.y, c.y)) {
            sum += o.x;
            weight += 1.0;
        }
    }
    return vec2(weight > 0.0 ? sum / weight : c.x, c.y);
}
#endif


void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
#if STAGE == 0
    o_ao = vec4(occlusion(px), 0.0, 1.0);
#else
    o_ao = vec4(blurred(px), 0.0, 1.0);
#endif
}
