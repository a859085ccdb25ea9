#version 330 core
// emissive.frag — the emissive pass: an emitting object's emitted radiance (linear, glTF's
// emissiveTexture x emissiveFactor x KHR_materials_emissive_strength, multiplied on upload),
// added into the luminance buffer on the pixels where the G-buffer's depth says it is seen.

in vec3 v_position;
in vec3 v_normal;
in vec4 v_tangent;
in vec2 v_uv;

uniform sampler2D u_emissive;
#include "coverage.glsl" // alpha testing, as in the G-buffer pass

out vec4 o_luminance;

void main() {
    cut_by_coverage(v_uv, 1.0);
    o_luminance = vec4(texture(u_emissive, v_uv).rgb, 0.0);
}
