#version 330 core
// gbuffer.vert — transforms an object into world space for the G-buffer pass.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_tangent; // xyz tangent, w handedness
layout(location = 4) in vec4 a_color;   // linear vertex colour (glTF COLOR_0), white if none

uniform mat4 u_model;
uniform mat3 u_normal_matrix; // inverse transpose of the model matrix's upper 3x3
uniform mat4 u_view_projection;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_tangent;
out vec2 v_uv;
out vec4 v_color;

void main() {
    vec4 world = u_model * vec4(a_position, 1.0);
    v_position = world.xyz;
    v_normal = u_normal_matrix * a_normal;
    // Tangents transform with the model matrix itself (they lie in the surface).
    v_tangent = vec4(mat3(u_model) * a_tangent.xyz, a_tangent.w);
    v_uv = a_uv;
    v_color = a_color;
    gl_Position = u_view_projection * world;
}
