// Exercise 05's harness (Phong, stage 1): the student's phong_vertex(P, n) runs once per vertex; its result is
// interpolated and handed to phong_pixel as c, beside the interpolated position and normal.
#include "lighting.glsl"
#include "stages.glsl"
out vec3 v_color;
#ifdef TWO_SIDED
out vec3 v_color_back;
#endif
