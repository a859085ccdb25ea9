#version 330 core
// shadow_cube.frag — one face of a point light's cube shadow map: instead of the projected
// depth, store the distance to the light divided by u_far, the same in every face, so the
// lighting pass compares with length(P - light) / far whatever the direction.

in vec3 v_world;
in vec2 v_uv;

uniform vec3 u_light_position;
uniform float u_far;
#include "coverage.glsl" // alpha testing, as shadow.frag

void main() {
    cut_by_coverage(v_uv, 1.0);
    // (Writing gl_FragDepth bypasses glPolygonOffset: cube maps take their bias in the
    // lighting pass instead.)
    float d = length(v_world - u_light_position) / u_far;
    gl_FragDepth = d;
}
