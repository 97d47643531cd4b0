// The illumination model, written once (its NumPy twin is shading_lab/reference/lighting.py):
//
//   R = ka*Ia + sum_i att_i * spot_i * [ kd*I_i*max(0, n.l_i) + ks*I_i*max(0, e.r_i)^p ],  r = 2(n.l)n - l
//
// evaluated in eye space (the eye at the origin). Which lights and terms exist is decided by #defines that
// the program builder inserts after #version, so a scene compiles only the code it uses. The `exercise-hook`
// comments mark the pieces an exercise's harness replaces with calls to a student's functions (docs/exercises.md).
#include "blocks.glsl"

const float MIN_LENGTH_SQUARED = 1e-30;          // below this a vector has no direction: normalize gives 0
const float MAX_LENGTH_SQUARED = 1e30;           // above this dot(v, v) is near float32 overflow: rescale first
const float MIN_ATTENUATION_DENOMINATOR = 1e-6;  // kc + kl*d + kq*d^2 never divides by less than this
const float RESCALE_HUGE = 8.4703295e-22;      // 2^-70: any finite float32 vector times this has a finite |v|^2
const float FLOAT32_MIN_NORMAL = 1.17549435e-38; // 2^-126: safe_pow flushes results below it to 0, as GPUs may

#if NUM_DIR_LIGHTS > 0
struct DirectionalLight {
    vec4 to_light;      // xyz: unit vector towards the light (minus the direction it travels)
    vec4 color;         // rgb: intensity I
};
#endif

#if NUM_POINT_LIGHTS > 0
struct PointLight {
    vec4 position;      // xyz: eye-space position
    vec4 color;
    vec4 attenuation;   // xyz: kc, kl, kq
};
#endif

#if NUM_SPOT_LIGHTS > 0
struct SpotLight {
    vec4 position;
    vec4 color;
    vec4 attenuation;
    vec4 axis;          // xyz: unit direction the spot points
    vec4 cone;          // x: cos(cutoff), y: exponent, z: cutoff in degrees (for shader folders that want the angle)
};
#endif

layout(std140) uniform Lights {
    vec4 ambient_light;     // rgb: Ia
#if NUM_DIR_LIGHTS > 0
    DirectionalLight dir_lights[NUM_DIR_LIGHTS];
#endif
#if NUM_POINT_LIGHTS > 0
    PointLight point_lights[NUM_POINT_LIGHTS];
#endif
#if NUM_SPOT_LIGHTS > 0
    SpotLight spot_lights[NUM_SPOT_LIGHTS];
#endif
};

// normalize(x) is x / length(x) (GLSL 4.60 8.5 "Geometric Functions"): 0/0 for x = 0, and inversesqrt(0) is undefined
// (8.2); here a vector with |v|^2 <= MIN_LENGTH_SQUARED has no direction and normalizes to the zero vector. Where
// dot(v, v) would overflow float32 (a cross product of edges 1e10 long, in flat mode) v is scaled by 2^-70 first,
// which keeps |v|^2 finite for any finite v and exact in direction; float64 needs no such step, so the NumPy twin has
// none. Selects, not branches: a software rasterizer runs both sides of a branch its pixels disagree on.
vec3 safe_normalize(vec3 v) {
#ifdef USE_GUARDS
    float len2 = dot(v, v);
    bool huge = len2 >= MAX_LENGTH_SQUARED;
    vec3 w = huge ? v * RESCALE_HUGE : v;
    float w2 = huge ? dot(w, w) : len2;
    return len2 > MIN_LENGTH_SQUARED ? w * inversesqrt(w2) : vec3(0.0);
#else
    return normalize(v);
#endif
}

// pow(x, y) is undefined for x < 0 and for x = 0, y <= 0 (GLSL 8.2 "Exponential Functions"); here 0^0 = 1, x <= 0
// gives 0 otherwise, and a result below the smallest normal float (an underflow, a denormal) is exactly 0.
float safe_pow(float x, float p) {
#ifdef USE_GUARDS
    float r = pow(x, p);
    r = r < FLOAT32_MIN_NORMAL ? 0.0 : r;
    return x > 0.0 ? r : (p == 0.0 ? 1.0 : 0.0);
#else
    return pow(x, p);
#endif
}

// exercise-hook: lighting-includes

vec3 ambient_term() {
#ifdef USE_AMBIENT
    // exercise-hook: ambient begin
    return material_ka.rgb * ambient_light.rgb;
    // exercise-hook: ambient end
#else
    return vec3(0.0);
#endif
}

#ifdef USE_SPECULAR
// The cosine the specular term raises to the power p: e.r, or n.h with USE_BLINN. Clamped to [0, 1], not only
// max(0, .): float32 can round a cosine of unit vectors to 1 + 1 ulp, and (1 + 2^-23)^p overflows for large p.
float specular_cosine(vec3 N, vec3 V, vec3 L, float n_dot_l) {
#ifdef USE_BLINN
    return clamp(dot(N, safe_normalize(L + V)), 0.0, 1.0);
#else
    return clamp(dot(V, 2.0 * n_dot_l * N - L), 0.0, 1.0);
#endif
}
#endif

// Diffuse plus specular of one light arriving from unit direction L with intensity I, before att and spot.
vec3 direct_term(vec3 N, vec3 V, vec3 L, vec3 I) {
    float n_dot_l = dot(N, L);
    vec3 color = vec3(0.0);
#ifdef USE_DIFFUSE
    // exercise-hook: diffuse begin
    color += material_kd.rgb * I * max(0.0, n_dot_l);
    // exercise-hook: diffuse end
#endif
#ifdef USE_SPECULAR
    // exercise-hook: specular begin
    if (n_dot_l > 0.0) {
        color += material_ks.rgb * I * safe_pow(specular_cosine(N, V, L, n_dot_l), shininess);
    }
    // exercise-hook: specular end
#endif
    return color;
}

#if NUM_POINT_LIGHTS > 0 || NUM_SPOT_LIGHTS > 0
float attenuation(vec3 k, float d) {
#ifdef USE_ATTENUATION
    // exercise-hook: attenuation begin
    float denominator = k.x + k.y * d + k.z * d * d;
#ifdef USE_GUARDS
    denominator = max(denominator, MIN_ATTENUATION_DENOMINATOR);
#endif
    return 1.0 / denominator;
    // exercise-hook: attenuation end
#else
    return 1.0;
#endif
}
#endif

// The radiance leaving eye-space point P with unit normal N towards the eye along unit V.
vec3 shade(vec3 P, vec3 N, vec3 V) {
    // exercise-hook: eye-vector
    vec3 color = ambient_term();
#if NUM_DIR_LIGHTS > 0
    for (int i = 0; i < NUM_DIR_LIGHTS; ++i) {
        color += direct_term(N, V, dir_lights[i].to_light.xyz, dir_lights[i].color.rgb);
    }
#endif
#if NUM_POINT_LIGHTS > 0
    for (int i = 0; i < NUM_POINT_LIGHTS; ++i) {
        vec3 to_light = point_lights[i].position.xyz - P;
        float att = attenuation(point_lights[i].attenuation.xyz, length(to_light));
        color += att * direct_term(N, V, safe_normalize(to_light), point_lights[i].color.rgb);
    }
#endif
#if NUM_SPOT_LIGHTS > 0
    for (int i = 0; i < NUM_SPOT_LIGHTS; ++i) {
        vec3 to_light = spot_lights[i].position.xyz - P;
        vec3 L = safe_normalize(to_light);
        // exercise-hook: spot begin
        float cos_angle = dot(-L, spot_lights[i].axis.xyz);
        float spot = cos_angle >= spot_lights[i].cone.x ? safe_pow(clamp(cos_angle, 0.0, 1.0), spot_lights[i].cone.y) : 0.0;
        // exercise-hook: spot end
        float att = attenuation(spot_lights[i].attenuation.xyz, length(to_light));
        color += att * spot * direct_term(N, V, L, spot_lights[i].color.rgb);
    }
#endif
    return color;
}
