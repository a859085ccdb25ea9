// lights.glsl — what a light delivers to a point, and the one encoding of a light that every
// lighting program reads (filled by `lighting::pack_light` in src/render/lighting.rs).
// The CPU mirror is `reference::lights` (`towards`, `shade`) in src/reference/lights.rs.

// A punctual light is taken to occupy 1 cm (Filament's choice): the inverse square stops
// growing closer than that, so a light on a surface gives a finite radiance.
const float MIN_DISTANCE2 = 1e-4;

// Radiance arriving at P from a light, and the unit direction L towards it (zero when the
// light is at P itself: it then reaches no direction, and adds nothing).
//   kind 0 point:       color / d^2                       (pure inverse square, the paper's)
//   kind 1 spot:        the same x smoothstep(cos outer, cos inner, cos angle to the axis)
//   kind 2 directional: color, along -direction           (an irradiance: no falloff)
// `range` > 0 windows the inverse square to zero at that distance (KHR_lights_punctual's
// clamp(1 - (d/range)^4, 0, 1)^2); `squared_ramp` fades a spot by t^2 (glTF's) instead of
// smoothstep, t linear in the cosine between the outer and the inner cone.
vec3 incident_radiance(int kind, vec3 position, vec3 direction, vec2 spot_cos, vec3 color,
                       float range, bool squared_ramp, vec3 P, out vec3 L) {
    if (kind == 2) {
        L = -direction;
        return color;
    }
    vec3 to_light = position - P;
    float distance2 = dot(to_light, to_light);
    L = distance2 > 0.0 ? to_light * inversesqrt(distance2) : vec3(0.0);
    float d2 = max(distance2, MIN_DISTANCE2); // as reference::lights::towards clamps it
    vec3 radiance = color / d2;
    if (range > 0.0) {
        float r = d2 / (range * range);
        float window = clamp(1.0 - r * r, 0.0, 1.0);
        radiance *= window * window;
    }
    if (kind == 1) {
        float cos_angle = dot(-L, direction);
        if (squared_ramp) {
            float t = clamp((cos_angle - spot_cos.x) / (spot_cos.y - spot_cos.x), 0.0, 1.0);
            radiance *= t * t;
        } else {
            radiance *= smoothstep(spot_cos.x, spot_cos.y, cos_angle);
        }
    }
    return radiance;
}

// One light, std140: five vec4 and a mat4 (144 bytes), as `GpuLight` packs it.
struct Light {
    vec4 position_kind;  // xyz position; w kind (0 point, 1 spot, 2 directional)
    vec4 direction_cos;  // xyz unit direction (spot axis / direction of travel); w cos(outer)
    vec4 color_cos;      // xyz color * intensity; w cos(inner)
    vec4 shadow;         // x mode (0 none, 1 a layer of the map array, 2 the cube map);
                         // y layer; z filter radius in texture units; w range (0: none)
    vec4 cube;           // x far (stored depth = distance / far); y bias in stored units;
                         // z 1 for glTF's squared spot ramp, 0 for smoothstep
    mat4 shadow_vp;      // world → the light's shadow clip space (mode 1)
};

#ifndef MAX_LIGHTS
#define MAX_LIGHTS 32
#endif
layout(std140) uniform Lights {
    Light u_lights[MAX_LIGHTS];
};

vec3 light_radiance(Light l, vec3 P, out vec3 L) {
    return incident_radiance(int(l.position_kind.w), l.position_kind.xyz, l.direction_cos.xyz,
                             vec2(l.direction_cos.w, l.color_cos.w), l.color_cos.xyz,
                             l.shadow.w, l.cube.z > 0.5, P, L);
}
