#version 330 core
// Exercise 05's harness (Phong, stage 2): the student's phong_pixel(c, P, n) gives each pixel its colour from the
// interpolated position P and normal n (not renormalized here: that is the student's job).
#include "lighting.glsl"
#include "stages.glsl"

in vec3 v_eye;
in vec3 v_normal;
in vec3 v_color;
#ifdef TWO_SIDED
in vec3 v_color_back;
#endif

layout(location = 0) out vec4 frag_color;

void main() {
#ifdef TWO_SIDED
    vec3 c = gl_FrontFacing ? v_color : v_color_back;
    vec3 n = gl_FrontFacing ? v_normal : -v_normal;
#else
    vec3 c = v_color;
    vec3 n = v_normal;
#endif
    frag_color = vec4(phong_pixel(c, v_eye, n), 1.0);
}
