#version 330 core
// shadow.vert — the shadow pass: the scene seen from the light, depth only.

layout(location = 0) in vec3 a_position;
layout(location = 2) in vec2 a_uv;

uniform mat4 u_model;
uniform mat4 u_light_view_projection;

out vec3 v_world; // for the cube map's distance (shadow_cube.frag)
out vec2 v_uv;    // for alpha testing

void main() {
    vec4 world = u_model * vec4(a_position, 1.0);
    v_world = world.xyz;
    v_uv = a_uv;
    gl_Position = u_light_view_projection * world;
}
