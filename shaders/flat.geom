#version 330 core
// Flat shading: one lighting computation per triangle, at its center, with its face normal (b-a)x(c-a).
#include "lighting.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 v_eye[];
// exercise-hook: flat-geometry-inputs
flat out vec3 g_color;
#ifdef TWO_SIDED
flat out vec3 g_color_back;
#endif

void main() {
    vec3 center = (v_eye[0] + v_eye[1] + v_eye[2]) / 3.0;
    // exercise-hook: face-normal begin
    vec3 N = safe_normalize(cross(v_eye[1] - v_eye[0], v_eye[2] - v_eye[0]));
    // exercise-hook: face-normal end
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
