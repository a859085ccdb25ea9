// material.glsl — sampling an object's maps through the uv stored in the G-buffer.
//
// A fullscreen pass has no mesh, so the mip level comes from how the G-buffer's uv changes
// between neighbouring pixels. Across a silhouette or a UV seam the change is meaningless (it
// would select the blurriest mip), but a seam or an edge is only ever on one side of a pixel:
// along each axis the smaller of the two one-sided differences, to the pixel before and to the
// pixel after, is the surface's own. A neighbour on the background (all of layer b zero) is
// left out. So a tiled floor minified at a distance gets its mips, and a seam stays sharp.

// The uv change per pixel along `axis` at `px`, from layer b of the paper's G-buffer.
vec2 uv_step(sampler2D layer_b, ivec2 px, ivec2 axis, vec2 uv) {
    ivec2 last = textureSize(layer_b, 0) - 1;
    vec4 before = texelFetch(layer_b, clamp(px - axis, ivec2(0), last), 0);
    vec4 after = texelFetch(layer_b, clamp(px + axis, ivec2(0), last), 0);
    vec2 d0 = uv - before.zw;
    vec2 d1 = after.zw - uv;
    bool has0 = before != vec4(0.0) && px - axis == clamp(px - axis, ivec2(0), last);
    bool has1 = after != vec4(0.0) && px + axis == clamp(px + axis, ivec2(0), last);
    if (has0 && has1) return dot(d0, d0) <= dot(d1, d1) ? d0 : d1;
    if (has0) return d0;
    if (has1) return d1;
    return vec2(0.0);
}

// A map at uv, its mip level from the uv changes dx, dy across a pixel. Drawing the object's
// own triangles (the forward frame), those are the fragment's own derivatives, which
// texture() takes itself: llvmpipe then computes the level once a 2x2 quad, where
// textureGrad makes it compute one at every pixel from the same derivatives (4% of the
// viewer look's frame; docs/performance.md, "The gamma and the resolve's samples compiled
// in").
vec4 sample_material(sampler2D map, vec2 uv, vec2 dx, vec2 dy) {
#if defined(FORWARD) && FORWARD
    return texture(map, uv);
#else
    return textureGrad(map, uv, dx, dy);
#endif
}
