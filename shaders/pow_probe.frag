#version 330 core
// The stability study's pow probe (shading_lab/study/stability/eps.py): lighting.glsl's own direct_term
// (ks = I = 1, specular only) on one unit (N, L, V) per pixel, read from float32 textures. Out: the specular
// term, the cosine s it raised to the power p (the same function direct_term calls), and n.l.
#include "lighting.glsl"

uniform sampler2D probe_n;
uniform sampler2D probe_l;
uniform sampler2D probe_v;

layout(location = 0) out vec4 result;

void main() {
    ivec2 at = ivec2(gl_FragCoord.xy);
    vec3 N = texelFetch(probe_n, at, 0).xyz;
    vec3 L = texelFetch(probe_l, at, 0).xyz;
    vec3 V = texelFetch(probe_v, at, 0).xyz;
    float n_dot_l = dot(N, L);
    result = vec4(direct_term(N, V, L, vec3(1.0)).r, specular_cosine(N, V, L, n_dot_l), n_dot_l, 0.0);
}
