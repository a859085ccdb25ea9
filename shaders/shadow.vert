#version 330 core
// shadow.vert — the shadow pass: the scene seen from the light, depth only.

layout(location = 0) in vec3 a_position;

uniform mat4 u_model;
uniform mat4 u_light_view_projection;

out vec3 v_world; // for the cube map's distance (shadow_cube.frag)

void main() {
    vec4 world = u_model * vec4(a_position, 1.0);
    v_world = world.xyz;
    gl_Position = u_light_view_projection * world;
}
