// material.glsl — sampling an object's maps through the uv stored in the G-buffer.
//
// A fullscreen pass has no mesh, so the mip level comes from how the G-buffer's uv changes
// between neighbouring pixels. Where a neighbour belongs to another surface (a silhouette, a
// UV seam) that difference is meaningless and would select the blurriest mip: such jumps are
// treated as magnification instead.

const float MAX_UV_STEP = 0.1; // a change in uv larger than this per pixel is a discontinuity

vec4 sample_material(sampler2D map, vec2 uv) {
    vec2 dx = dFdx(uv);
    vec2 dy = dFdy(uv);
    if (dot(dx, dx) > MAX_UV_STEP * MAX_UV_STEP) dx = vec2(0.0);
    if (dot(dy, dy) > MAX_UV_STEP * MAX_UV_STEP) dy = vec2(0.0);
    return textureGrad(map, uv, dx, dy);
}
