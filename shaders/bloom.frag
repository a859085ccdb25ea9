#version 330 core
// bloom.frag — physically based bloom, beyond the paper (Jimenez 2014, "Next generation post
// processing in Call of Duty: Advanced Warfare"): the luminance buffer, still in HDR before the
// tone map, is halved level by level with a 13-tap filter, blurred back up level by level with
// a 3x3 tent, and mixed into the frame. Every filter's weights sum to 1 and the mix is
// (1 - intensity) frame + intensity glow, so the light is spread, never added.
//   STAGE 0  down:  level i+1 from level i (the frame for the first)
//   STAGE 1  up:    up_i = mix(down_i, tent(up_i+1), u_radius)
//   STAGE 2  mix:   out = mix(frame, tent(up_0), u_intensity), at the frame's size

uniform sampler2D u_source;  // the level read: bilinear, clamped to its edge
uniform sampler2D u_level;   // STAGE 1: this level's downsampled image
uniform sampler2D u_frame;   // STAGE 2: the frame's luminance
uniform vec2 u_size;         // the target's size in texels
uniform vec2 u_texel;        // 1 / u_source's size
uniform float u_radius;      // STAGE 1: how much of the wider levels each level keeps
uniform float u_intensity;   // STAGE 2: the glow's share of the frame

out vec4 o_color;

#ifndef STAGE
#define STAGE 0
#endif

vec3 tap(vec2 uv, float x, float y) {
    return texture(u_source, uv + vec2(x, y) * u_texel).rgb;
}

// The 3x3 tent around uv, one source texel apart: weights 1 2 1 / 2 4 2 / 1 2 1 over 16.
vec3 tent(vec2 uv) {
    vec3 s = 4.0 * tap(uv, 0.0, 0.0);
    s += 2.0 * (tap(uv, -1.0, 0.0) + tap(uv, 1.0, 0.0) + tap(uv, 0.0, -1.0) + tap(uv, 0.0, 1.0));
    s += tap(uv, -1.0, -1.0) + tap(uv, 1.0, -1.0) + tap(uv, -1.0, 1.0) + tap(uv, 1.0, 1.0);
    return s / 16.0;
}

void main() {
    vec2 uv = gl_FragCoord.xy / u_size;
#if STAGE == 0
    // Jimenez's 13 taps, each a bilinear 2x2 average (the target texel's centre is a corner of
    // the source's): the inner box weighs 0.5, the four overlapping outer boxes 0.125 each.
    vec3 a = tap(uv, -2.0, 2.0), b = tap(uv, 0.0, 2.0), c = tap(uv, 2.0, 2.0);
    vec3 d = tap(uv, -2.0, 0.0), e = tap(uv, 0.0, 0.0), f = tap(uv, 2.0, 0.0);
    vec3 g = tap(uv, -2.0, -2.0), h = tap(uv, 0.0, -2.0), i = tap(uv, 2.0, -2.0);
    vec3 j = tap(uv, -1.0, 1.0), k = tap(uv, 1.0, 1.0);
    vec3 l = tap(uv, -1.0, -1.0), m = tap(uv, 1.0, -1.0);
    vec3 s = (j + k + l + m) * 0.125
           + (a + c + g + i) * 0.03125
           + (b + d + f + h) * 0.0625
           + e * 0.125;
    o_color = vec4(s, 1.0);
#elif STAGE == 1
    o_color = vec4(mix(texture(u_level, uv).rgb, tent(uv), u_radius), 1.0);
#else
    vec3 frame = texelFetch(u_frame, ivec2(gl_FragCoord.xy), 0).rgb;
    o_color = vec4(mix(frame, tent(uv), u_intensity), 1.0);
#endif
}
