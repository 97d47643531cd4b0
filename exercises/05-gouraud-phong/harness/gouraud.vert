#version 330 core
// Exercise 05's harness (Gouraud, stage 1): the student's gouraud_vertex(P, n) runs once per vertex; its result is
// interpolated by the rasterizer and handed to gouraud_pixel in stage 2.
#include "lighting.glsl"
#include "stages.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

out vec3 v_eye;
out vec3 v_normal;
out vec3 v_color;
#ifdef TWO_SIDED
out vec3 v_color_back;
#endif

void main() {
    vec4 eye = modelview * vec4(in_position, 1.0);
    vec3 n = mat3(normal_matrix) * in_normal;
    v_eye = eye.xyz;
    v_normal = n;
    v_color = gouraud_vertex(eye.xyz, n);
#ifdef TWO_SIDED
    v_color_back = gouraud_vertex(eye.xyz, -n);
#endif
    gl_Position = projection * eye;
}
