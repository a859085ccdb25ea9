#version 330 core
// tonemap.frag — the final pass: HDR luminance to display values.
//   exponential tone mapping:  c = 1 - exp(-L * exposure)
//   gamma:                     c^(1/gamma), or, with an sRGB target, the exact sRGB curve
//                              applied by the hardware (GL_FRAMEBUFFER_SRGB).

uniform sampler2D u_luminance;
uniform float u_exposure;
uniform float u_inv_gamma; // 1/gamma; 1.0 when the target encodes sRGB itself

out vec4 o_color;

void main() {
    vec3 L = texelFetch(u_luminance, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 c = vec3(1.0) - exp(-L * u_exposure);
    o_color = vec4(pow(c, vec3(u_inv_gamma)), 1.0);
}
