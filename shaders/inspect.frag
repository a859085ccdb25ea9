#version 330 core
// inspect.frag — the teaching views: one intermediate buffer of the frame as a picture.
// Each view is declared by the pass that makes the buffer (its `INFO.views`), with its mode:
//   1 position (scaled to the scene's bounds)   2 normal (n * 0.5 + 0.5)   3 uv (fract)
//   4 albedo (as sampled, sRGB-encoded for display)   5 metalness   6 roughness   7 occlusion
//   8 a light's shadow map (linear depth, near = white)
//   9 luminance in false colour over [u_range.x, u_range.y] (log10), with a legend bar;
//     NaN or infinite pixels in magenta
//  10 a pass's one-channel output in grey, 0 black, 1 white (e.g. the SSAO buffer)
// The material views (4-7) are drawn per object with the stencil test, so each object's maps
// are bound.

#include "gbuffer.glsl"

uniform sampler2DArray u_depth; // a shadow map array, read as raw depth (no comparison)
uniform sampler2D u_luminance;
uniform sampler2D u_show;       // the output shown by modes 10 (grey) and 11 (colour)
uniform float u_exposure;       // mode 11's

uniform int u_mode;
uniform vec3 u_bounds_min;
uniform vec3 u_bounds_size;
uniform vec2 u_viewport;
uniform vec2 u_near_far;
uniform vec2 u_range;           // log10 of the luminance shown as the coldest / hottest colour

out vec4 o_color;

vec3 srgb_encode(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// A perceptually ordered colour map (dark blue → cyan → green → yellow → red), t in 0..1.
vec3 false_colour(float t) {
    t = clamp(t, 0.0, 1.0);
    vec3 c0 = vec3(0.05, 0.03, 0.35), c1 = vec3(0.0, 0.55, 0.85), c2 = vec3(0.2, 0.8, 0.3);
    vec3 c3 = vec3(0.95, 0.85, 0.1), c4 = vec3(0.85, 0.1, 0.05);
    float s = t * 4.0;
    if (s < 1.0) return mix(c0, c1, s);
    if (s < 2.0) return mix(c1, c2, s - 1.0);
    if (s < 3.0) return mix(c2, c3, s - 2.0);
    return mix(c3, c4, s - 3.0);
}

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    vec2 screen = gl_FragCoord.xy / u_viewport;
    if (u_mode == 8) {
        float d = texture(u_depth, vec3(screen, 0.0)).r;
        float n = u_near_far.x, f = u_near_far.y;
        float z = 2.0 * n * f / (f + n - (d * 2.0 - 1.0) * (f - n)); // NDC depth → distance
        float t = d >= 1.0 ? 1.0 : (z - n) / (f - n);
        o_color = vec4(vec3(1.0 - t), 1.0);
        return;
    }
    if (u_mode == 9) {
        // Legend: the bottom 4% of the image is the colour bar, cold (left) to hot (right).
        if (screen.y < 0.04) {
            o_color = vec4(false_colour(screen.x), 1.0);
            return;
        }
        vec3 L = texelFetch(u_luminance, px, 0).rgb;
        // Non-finite luminance is a bug to see, not a colour to scale: magenta.
        if (any(isnan(L)) || any(isinf(L))) {
            o_color = vec4(1.0, 0.0, 1.0, 1.0);
            return;
        }
        float y = dot(L, vec3(0.2126, 0.7152, 0.0722)); // luminance of linear Rec. 709 RGB
        float t = (log(max(y, 1e-12)) / log(10.0) - u_range.x) / max(u_range.y - u_range.x, 1e-6);
        o_color = vec4(false_colour(t), 1.0);
        return;
    }
    if (u_mode == 11) {
        // A colour output, sampled at this pixel's place: the paper's tone map, gamma 2.2.
        vec3 L = max(texture(u_show, screen).rgb, 0.0) * u_exposure;
        o_color = vec4(pow(1.0 - exp(-L), vec3(1.0 / 2.2)), 1.0);
        return;
    }
    if (u_mode == 10) {
        // Sampled at this pixel's place, whatever the output's resolution (SSAO's is half).
        o_color = vec4(vec3(clamp(texture(u_show, screen).r, 0.0, 1.0)), 1.0);
        return;
    }
    Surface s = read_surface(px);
    vec3 c;
    if (u_mode == 1) c = (s.P - u_bounds_min) / u_bounds_size;
    else if (u_mode == 2) c = s.N * 0.5 + 0.5;
    else if (u_mode == 3) c = vec3(fract(s.uv), 0.0);
    else {
        SurfaceMaterial m = read_material(s, px);
        if (u_mode == 4) c = srgb_encode(clamp(m.albedo, 0.0, 1.0));
        else if (u_mode == 5) c = vec3(m.metalness);
        else if (u_mode == 6) c = vec3(m.roughness);
        else c = vec3(m.occlusion);
    }
    o_color = vec4(clamp(c, 0.0, 1.0), 1.0);
}
