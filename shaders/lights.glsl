// lights.glsl — what a light delivers to a point, and the Poisson disk of the soft shadow
// filter; shared by lighting.frag (one light per pass) and lighting_loop.frag (many per pass).
// The CPU mirror is `brdf::shade` in src/brdf.rs.

// Radiance arriving at P from a light, and the unit direction L towards it.
//   kind 0 point:       color / d^2                       (pure inverse square, the paper's)
//   kind 1 spot:        the same x smoothstep(cos outer, cos inner, cos angle to the axis)
//   kind 2 directional: color, along -direction           (an irradiance: no falloff)
vec3 incident_radiance(int kind, vec3 position, vec3 direction, vec2 spot_cos, vec3 color,
                       vec3 P, out vec3 L) {
    if (kind == 2) {
        L = -direction;
        return color;
    }
    vec3 to_light = position - P;
    float distance2 = dot(to_light, to_light);
    L = to_light * inversesqrt(distance2);
    vec3 radiance = color / distance2;
    if (kind == 1) radiance *= smoothstep(spot_cos.x, spot_cos.y, dot(-L, direction));
    return radiance;
}

// A Poisson disk of 16 points in the unit disk (minimum distance ~0.33).
const vec2 POISSON[16] = vec2[](
    vec2(-0.94201624, -0.39906216), vec2(0.94558609, -0.76890725),
    vec2(-0.09418410, -0.92938870), vec2(0.34495938, 0.29387760),
    vec2(-0.91588581, 0.45771432), vec2(-0.81544232, -0.87912464),
    vec2(-0.38277543, 0.27676845), vec2(0.97484398, 0.75648379),
    vec2(0.44323325, -0.97511554), vec2(0.53742981, -0.47373420),
    vec2(-0.26496911, -0.41893023), vec2(0.79197514, 0.19090188),
    vec2(-0.24188840, 0.99706507), vec2(-0.81409955, 0.91437590),
    vec2(0.19984126, 0.78641367), vec2(0.14383161, -0.14100790));

// Tap i of a disk of `radius` (texture units), rotated by `rot`; taps past 16 reuse the disk
// at half the radius.
vec2 poisson_tap(int i, mat2 rot, float radius) {
    return rot * POISSON[i % 16] * radius * (i < 16 ? 1.0 : 0.5);
}

// Per-pixel rotation of the disk, so that the taps' pattern becomes noise instead of banding.
mat2 disk_rotation() {
    float a = 6.2831853 * fract(sin(dot(gl_FragCoord.xy, vec2(12.9898, 78.233))) * 43758.5453);
    float c = cos(a), s = sin(a);
    return mat2(c, s, -s, c);
}
