// shadows.glsl — how much of a light reaches P past its shadow map: 1 lit, 0 in shadow.
// Shared by every lighting program (lighting.frag, per light or looped) and written once.
//
// A 2D map is one layer of a depth array (the per-light mode's one reused map is an array of
// one layer; the single-pass mode puts up to 32 lights' maps in one array). One bilinear
// hardware comparison gives a 2x2 PCF edge; with taps > 1 the comparisons of a rotated Poisson
// disk are averaged. Points outside a map's frustum read its border (depth 1) and are lit.

// SHADOW_LOOKUP, compiled in: the kind of map and the filter — 0 / 1 2D maps (or none) with one
// comparison / the Poisson disk, 2 / 3 the cube map (a point light's, one a pass; never the
// loop's, whose lights the schedule gives 2D maps) with one comparison / the disk. llvmpipe
// sampled both kinds of map, and ran the disk's loop for one tap, at every pixel while these
// were chosen at run time (docs/performance.md, "Constant materials").
#ifndef SHADOW_LOOKUP
#define SHADOW_LOOKUP 1
#endif
#define CUBE_SHADOWS (SHADOW_LOOKUP >= 2)
#define DISK_FILTER (SHADOW_LOOKUP == 1 || SHADOW_LOOKUP == 3)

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
#if !DISK_FILTER
    return mat2(1.0); // no disk
#endif
    float a = 6.2831853 * fract(sin(dot(gl_FragCoord.xy, vec2(12.9898, 78.233))) * 43758.5453);
    float c = cos(a), s = sin(a);
    return mat2(c, s, -s, c);
}

// The normal-offset bias: P moved along its normal (turned towards the light L) by `k` map
// units — texels × 2 / size — in world units where P is, times the sine of the angle between
// the normal and L: nothing facing the light, most at grazing light, where the depth of a
// texel's neighbourhood changes fastest. A 2D map's texel at P is clip.w / |row 0 of vp|
// wide (orthographic or perspective alike); a cube face's (90°) is the distance to the light.
vec3 normal_offset(float k, int mode, mat4 vp, vec3 light, vec3 P, vec3 N, vec3 L) {
    if (k <= 0.0 || mode == 0) return P;
    float NoL = dot(N, L);
    vec3 n = NoL < 0.0 ? -N : N;
    float sine = sqrt(max(1.0 - NoL * NoL, 0.0));
    float world;
    if (mode == 1) {
        vec4 clip = vp * vec4(P, 1.0);
        world = clip.w / length(vec3(vp[0][0], vp[1][0], vp[2][0]));
    } else {
        world = length(P - light);
    }
    return P + n * (k * world * sine);
}

// Layer `layer` of `maps`, seen through `vp` (world → the light's clip space).
float visibility_map(sampler2DArrayShadow maps, float layer, mat4 vp, vec3 P, int taps,
                     float radius, mat2 rot) {
    vec4 clip = vp * vec4(P, 1.0);
    if (clip.w <= 0.0) return 1.0;
    vec3 tc = clip.xyz / clip.w * 0.5 + 0.5;
    if (tc.z >= 1.0) return 1.0;
#if !DISK_FILTER
    return texture(maps, vec4(tc.xy, layer, tc.z));
#endif
    // One loop for one tap too (at radius 0, the tap is tc.xy itself): llvmpipe runs both
    // sides of a branch, so a separate one-tap return would sample the map twice.
    taps = max(taps, 1);
    float r = taps > 1 ? radius : 0.0;
    float sum = 0.0;
    for (int i = 0; i < taps; i++) {
        sum += texture(maps, vec4(tc.xy + poisson_tap(i, rot, r), layer, tc.z));
    }
    return sum / float(taps);
}

// A point light's cube map around `light`, holding distance / `far`, compared with `bias`
// (in stored units) subtracted; the disk lies in the plane across the direction.
float visibility_cube(samplerCubeShadow cube, vec3 light, float far, float bias, vec3 P,
                      int taps, float radius, mat2 rot) {
    vec3 d = P - light;
    float ref = length(d) / far - bias;
    vec3 n = normalize(d);
    vec3 t = normalize(abs(n.y) < 0.99 ? cross(n, vec3(0, 1, 0)) : cross(n, vec3(1, 0, 0)));
    vec3 b = cross(n, t);
#if !DISK_FILTER
    return texture(cube, vec4(n, ref));
#endif
    taps = max(taps, 1);
    float r = taps > 1 ? radius : 0.0;
    float sum = 0.0;
    for (int i = 0; i < taps; i++) {
        vec2 o = poisson_tap(i, rot, r);
        sum += texture(cube, vec4(n + t * o.x + b * o.y, ref));
    }
    return sum / float(taps);
}
