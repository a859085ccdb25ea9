// brdf.glsl — the paper's Cook-Torrance BRDF, metalness workflow, one function per term.
// Mirrored line for line in src/reference/brdf.rs, which the tests compare against the GPU's output.
// Names follow Filament: D_ (distribution), G_ (geometry), F_ (Fresnel), Fd_ (diffuse);
// NoV = dot(N, V), NoL = dot(N, L), NoH = dot(N, H), VoH = dot(V, H).

const float PI = 3.14159265358979;

// Roughness below this makes D_GGX 0/0 at NoH = 1 (a perfect mirror has no finite lobe).
const float MIN_ROUGHNESS = 0.03;

// Trowbridge-Reitz / GGX normal distribution [Walter et al. 2007], with the common
// perceptual remapping alpha = roughness^2.
float D_GGX(float NoH, float roughness) {
    float a = roughness * roughness;
    float a2 = a * a;
    float d = NoH * NoH * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// Schlick's approximation of Smith's masking for GGX [Schlick 1994], k = (r + 1)^2 / 8
// (the "direct lighting" remapping of Karis 2013). X is V or L.
float G_SchlickGGX(float NoX, float roughness) {
    float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
    return NoX / (NoX * (1.0 - k) + k);
}

// Smith's separable geometry term: masking (view) times shadowing (light).
float G_Smith(float NoV, float NoL, float roughness) {
    return G_SchlickGGX(NoV, roughness) * G_SchlickGGX(NoL, roughness);
}

// Schlick's Fresnel approximation [Schlick 1994]: reflectance rises to 1 at grazing angles.
// The fifth power multiplied out, as the mirror's powi(5): llvmpipe runs pow as exp2(5 log2 x),
// 4% of a ten-light frame's instructions (docs/performance.md, "Schlick's fifth power").
vec3 F_Schlick(float VoH, vec3 F0) {
    float x = 1.0 - VoH;
    float x2 = x * x;
    return F0 + (1.0 - F0) * (x2 * x2 * x);
}

// Lambertian diffuse: scattered light leaves evenly in all directions.
vec3 Fd_Lambert(vec3 albedo) {
    return albedo / PI;
}

// Every factor of the paper's BRDF for one light direction (the BRDF term views show these,
// `--view brdf-d` and so on): N, V, L are unit vectors; V and L point away from the surface.
struct BrdfTerms {
    float D;       // distribution
    float G;       // geometry (masking-shadowing)
    vec3 F;        // Fresnel
    vec3 kD;       // diffuse weight: what the specular did not reflect, none for metals
    vec3 diffuse;  // kD * albedo / pi
    vec3 specular; // D G F / (4 NoV NoL + 0.001)
    float NoL;     // the cosine of the light's incidence
};

BrdfTerms brdf_terms(vec3 N, vec3 V, vec3 L, vec3 albedo, float metalness, float roughness) {
    roughness = clamp(roughness, MIN_ROUGHNESS, 1.0);
    // V + L vanishes when the light is exactly behind the surface from the eye: then nothing
    // is reflected (NoL or NoV is 0), and any unit H keeps the terms finite.
    vec3 VL = V + L;
    float VL2 = dot(VL, VL);
    vec3 H = VL2 > 1e-12 ? VL * inversesqrt(VL2) : N;
    // Clamped to 1 as well as 0: rounding makes dot(V, H) slightly over 1 when the light is at
    // the eye (V = L = H), and pow(1 - VoH, 5) of a negative number is NaN.
    float NoV = clamp(dot(N, V), 0.0, 1.0);
    float NoL = clamp(dot(N, L), 0.0, 1.0);
    float NoH = clamp(dot(N, H), 0.0, 1.0);
    float VoH = clamp(dot(V, H), 0.0, 1.0);

    // Dielectrics reflect about 4% at normal incidence, whatever their colour;
    // metals reflect their albedo.
    vec3 F0 = mix(vec3(0.04), albedo, metalness);

    BrdfTerms t;
    t.D = D_GGX(NoH, roughness);
    t.G = G_Smith(NoV, NoL, roughness);
    t.F = F_Schlick(VoH, F0);
    // kS is equal to Fresnel: what is reflected is not scattered. Metals scatter nothing.
    t.kD = (vec3(1.0) - t.F) * (1.0 - metalness);
    t.diffuse = t.kD * Fd_Lambert(albedo);
    // The 0.001 keeps the denominator finite at grazing angles (the original program's value).
    t.specular = t.D * t.G * t.F / (4.0 * NoV * NoL + 0.001);
    t.NoL = NoL;
    return t;
}

// Outgoing radiance per unit incoming radiance, f(l, v) * NoL, for one light direction.
vec3 surface_shading(vec3 N, vec3 V, vec3 L, vec3 albedo, float metalness, float roughness) {
    BrdfTerms t = brdf_terms(N, V, L, albedo, metalness, roughness);
    return (t.diffuse + t.specular) * t.NoL;
}

// Blinn-Phong, beyond the paper: the model it argues against, for the comparison
// ([render] shading = "phong"). Its parameters are converted from the metalness workflow —
// diffuse colour albedo * (1 - metalness), specular colour F0 = mix(0.04, albedo, metalness),
// shininess n = 2 / alpha^2 - 2 with alpha = roughness^2 (the Blinn-Phong exponent matching a
// Beckmann lobe of that width, Walter et al. 2007) — and the lobe normalised by (n + 8) / (8 pi)
// (Akenine-Moller et al., Real-Time Rendering), so that highlights are as bright. What it lacks
// is the point: no Fresnel (the specular colour is the same at every angle) and no energy split
// (diffuse is not reduced by what the specular reflects). An object may give its own
// parameters instead ([[object]] phong = { ... }). Mirrored by brdf::phong_params and
// brdf::blinn_phong.
struct PhongParams {
    vec3 diffuse;    // diffuse colour
    vec3 specular;   // specular colour
    float shininess; // exponent
};

PhongParams phong_params(vec3 albedo, float metalness, float roughness) {
    roughness = clamp(roughness, MIN_ROUGHNESS, 1.0);
    float alpha = roughness * roughness;
    PhongParams p;
    p.diffuse = albedo * (1.0 - metalness);
    p.specular = mix(vec3(0.04), albedo, metalness);
    p.shininess = 2.0 / (alpha * alpha) - 2.0;
    return p;
}

vec3 blinn_phong(vec3 N, vec3 V, vec3 L, PhongParams p) {
    vec3 VL = V + L;
    float VL2 = dot(VL, VL);
    vec3 H = VL2 > 1e-12 ? VL * inversesqrt(VL2) : N;
    float NoL = clamp(dot(N, L), 0.0, 1.0);
    float NoH = clamp(dot(N, H), 0.0, 1.0);
    vec3 diffuse = p.diffuse / PI;
    vec3 specular = p.specular * (p.shininess + 8.0) / (8.0 * PI) * pow(NoH, p.shininess);
    return (diffuse + specular) * NoL;
}

vec3 phong_shading(vec3 N, vec3 V, vec3 L, vec3 albedo, float metalness, float roughness) {
    return blinn_phong(N, V, L, phong_params(albedo, metalness, roughness));
}
