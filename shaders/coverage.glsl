// coverage.glsl — alpha testing (glTF alphaMode MASK), the same in every pass that draws the
// objects' own triangles: the G-buffer, the shadow maps (2D and cube) and the emission. A texel
// whose coverage is below the cutoff is cut away, so its holes are holes everywhere: seen, in
// shadows and in light. Opaque objects bind a coverage of 1 and a cutoff of 0.

uniform sampler2D u_alpha;     // coverage, first channel
uniform float u_alpha_factor;  // 1 for a map; a constant coverage's value (the map is white)
uniform float u_alpha_cutoff;

// Discards the fragment at `uv` when its coverage (times the vertex colour's alpha, `scale`)
// is below the cutoff.
void cut_by_coverage(vec2 uv, float scale) {
    if (texture(u_alpha, uv).r * u_alpha_factor * scale < u_alpha_cutoff) discard;
}
