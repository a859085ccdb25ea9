#version 330 core
// floor.frag — for `pbr-gl bench` only: reads exactly what one per-light lighting pass reads
// (the G-buffer, the material maps, one shadow comparison) and blends, with none of the
// shading math. The lighting pass's time over this one's is what the math costs.

#include "gbuffer.glsl"

uniform sampler2DArrayShadow u_shadow_maps;

out vec4 o_luminance;

void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
    Surface s = read_surface(px);
    SurfaceMaterial m = read_material(s, px);
    float shadow = texture(u_shadow_maps, vec4(fract(s.P.xz), 0.0, 0.5));
    // A tiny sum of everything read, so that no read can be optimised away.
    o_luminance = vec4((s.P + s.N + m.albedo + m.metalness + m.roughness + shadow) * 1e-20, 1.0);
}
