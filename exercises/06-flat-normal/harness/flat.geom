#version 330 core
// Exercise 06's harness (flat, stage 2): one lighting computation per triangle, at its center, with the student's
// face_normal(a, b, c, n_a, n_b, n_c).
#include "lighting.glsl"
#include "face_normal.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 v_eye[];
in vec3 v_normal[];
flat out vec3 g_color;
#ifdef TWO_SIDED
flat out vec3 g_color_back;
#endif

void main() {
    vec3 center = (v_eye[0] + v_eye[1] + v_eye[2]) / 3.0;
    vec3 N = face_normal(v_eye[0], v_eye[1], v_eye[2], v_normal[0], v_normal[1], v_normal[2]);
    vec3 V = safe_normalize(-center);
    vec3 color = shade(center, N, V);
#ifdef TWO_SIDED
    vec3 color_back = shade(center, -N, V);
#endif
    for (int i = 0; i < 3; ++i) {
        gl_Position = gl_in[i].gl_Position;
        g_color = color;
#ifdef TWO_SIDED
        g_color_back = color_back;
#endif
        EmitVertex();
    }
    EndPrimitive();
}
