#version 330 core
// fxaa.frag — FXAA 3.11 (Timothy Lottes, NVIDIA 2011), "PC quality" algorithm with preset 12's
// edge search (5 steps: 1, 1.5, 2, 4, 12 texels), on the tone-mapped, display-encoded image:
//   1. local contrast from the luma of the 4 neighbours: too little, and the pixel is left;
//   2. the edge's direction (horizontal or vertical) from the 3x3 luma second differences;
//   3. search along the edge both ways for its ends; the nearer end gives how far across the
//      edge this pixel's sample moves (a blend with the pixel across the edge);
//   4. a sub-pixel term for single-pixel features; the larger of the two offsets is used.
// Defaults of FXAA 3.11: sub-pixel quality 0.75, edge threshold 0.166, minimum 0.0833.

uniform sampler2D u_image; // the tone-mapped image, bilinear, clamped

out vec4 o_color;

const float SUBPIX = 0.75;
const float EDGE_THRESHOLD = 0.166;
const float EDGE_THRESHOLD_MIN = 0.0833;
const int STEPS = 5;
const float STEP[5] = float[5](1.0, 1.5, 2.0, 4.0, 12.0);

float luma(vec3 c) {
    return dot(c, vec3(0.299, 0.587, 0.114));
}

float luma_at(vec2 uv) {
    return luma(textureLod(u_image, uv, 0.0).rgb);
}

void main() {
    vec2 texel = 1.0 / vec2(textureSize(u_image, 0));
    vec2 uv = gl_FragCoord.xy * texel;
    vec3 centre = textureLod(u_image, uv, 0.0).rgb;
    float m = luma(centre);
    float n = luma_at(uv + vec2(0.0, texel.y));
    float s = luma_at(uv - vec2(0.0, texel.y));
    float e = luma_at(uv + vec2(texel.x, 0.0));
    float w = luma_at(uv - vec2(texel.x, 0.0));
    float lo = min(m, min(min(n, s), min(e, w)));
    float hi = max(m, max(max(n, s), max(e, w)));
    float range = hi - lo;
    if (range < max(EDGE_THRESHOLD_MIN, hi * EDGE_THRESHOLD)) {
        o_color = vec4(centre, 1.0);
        return;
    }
    float nw = luma_at(uv + vec2(-texel.x, texel.y));
    float ne = luma_at(uv + texel);
    float sw = luma_at(uv - texel);
    float se = luma_at(uv + vec2(texel.x, -texel.y));
    // 2. Direction: second differences across each axis, weighted as FXAA does.
    float horizontal = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    float vertical = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    bool is_horizontal = horizontal >= vertical;
    // Which side of the pixel the edge lies on: the steeper neighbour across it.
    float l1 = is_horizontal ? s : w;
    float l2 = is_horizontal ? n : e;
    float g1 = abs(l1 - m);
    float g2 = abs(l2 - m);
    float step_length = is_horizontal ? texel.y : texel.x;
    float edge_luma;
    float gradient;
    if (g1 >= g2) {
        step_length = -step_length;
        edge_luma = 0.5 * (l1 + m);
        gradient = g1;
    } else {
        edge_luma = 0.5 * (l2 + m);
        gradient = g2;
    }
    // 3. Walk along the edge, half a texel across it, until the luma leaves the edge's.
    vec2 along = is_horizontal ? vec2(texel.x, 0.0) : vec2(0.0, texel.y);
    vec2 start = uv + (is_horizontal ? vec2(0.0, 0.5 * step_length) : vec2(0.5 * step_length, 0.0));
    float scaled = 0.25 * gradient;
    vec2 p1 = start - along * STEP[0];
    vec2 p2 = start + along * STEP[0];
    float end1 = luma_at(p1) - edge_luma;
    float end2 = luma_at(p2) - edge_luma;
    bool done1 = abs(end1) >= scaled;
    bool done2 = abs(end2) >= scaled;
    for (int i = 1; i < STEPS && !(done1 && done2); ++i) {
        if (!done1) {
            p1 -= along * STEP[i];
            end1 = luma_at(p1) - edge_luma;
            done1 = abs(end1) >= scaled;
        }
        if (!done2) {
            p2 += along * STEP[i];
            end2 = luma_at(p2) - edge_luma;
            done2 = abs(end2) >= scaled;
        }
    }
    float d1 = is_horizontal ? uv.x - p1.x : uv.y - p1.y;
    float d2 = is_horizontal ? p2.x - uv.x : p2.y - uv.y;
    bool nearer1 = d1 < d2;
    float nearest = min(d1, d2);
    float edge_length = d1 + d2;
    // Only blend when the luma at the nearer end moves the other way from this pixel's.
    bool m_below = m - edge_luma < 0.0;
    bool good = ((nearer1 ? end1 : end2) < 0.0) != m_below;
    float edge_offset = good ? 0.5 - nearest / edge_length : 0.0;
    // 4. Sub-pixel aliasing: how far this pixel differs from its 3x3 neighbourhood's mean.
    float mean = (2.0 * (n + s + e + w) + (nw + ne + sw + se)) / 12.0;
    float sub = clamp(abs(mean - m) / range, 0.0, 1.0);
    sub = (-2.0 * sub + 3.0) * sub * sub;
    float sub_offset = sub * sub * SUBPIX;
    float offset = max(edge_offset, sub_offset);
    vec2 sample_uv = uv + (is_horizontal ? vec2(0.0, offset * step_length) : vec2(offset * step_length, 0.0));
    o_color = vec4(textureLod(u_image, sample_uv, 0.0).rgb, 1.0);
}
