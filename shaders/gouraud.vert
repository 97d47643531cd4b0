#version 330 core
// Gouraud shading: light each vertex with its vertex normal, clamp to [0, 1], interpolate the colour.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

out vec3 v_color;
#ifdef TWO_SIDED
out vec3 v_color_back;
#endif
// exercise-hook: gouraud-vertex-outputs

void main() {
    vec4 eye = modelview * vec4(in_position, 1.0);
    // exercise-hook: gouraud-vertex begin
    vec3 N = safe_normalize(mat3(normal_matrix) * in_normal);
    vec3 V = safe_normalize(-eye.xyz);
    v_color = clamp(shade(eye.xyz, N, V), 0.0, 1.0);
#ifdef TWO_SIDED
    v_color_back = clamp(shade(eye.xyz, -N, V), 0.0, 1.0);
#endif
    // exercise-hook: gouraud-vertex end
    gl_Position = projection * eye;
}
