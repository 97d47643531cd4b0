// Exercise 05's harness (Gouraud, stage 2): the student's gouraud_pixel(c, P, n) gives each pixel its colour from
// the interpolated vertex colour c (and the interpolated position and normal, which it should not need).
#include "lighting.glsl"
#include "stages.glsl"
in vec3 v_eye;
in vec3 v_normal;
#include "pixel_side.glsl"
