// Exercise 05's harness (Gouraud, stage 1): the student's gouraud_vertex(P, n) runs once per vertex; its result is
// interpolated by the rasterizer and handed to gouraud_pixel in stage 2, beside the position and the normal.
#include "stages.glsl"
out vec3 v_eye;
out vec3 v_normal;
