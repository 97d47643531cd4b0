// Exercise 05's harness (Phong, stage 2): the student's phong_pixel(c, P, n) gives each pixel its colour from the
// interpolated position P and normal n (not renormalized here: that is the student's job).
#include "stages.glsl"
in vec3 v_color;
#ifdef TWO_SIDED
in vec3 v_color_back;
#endif
#include "pixel_side.glsl"
