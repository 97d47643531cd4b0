// Exercise 06's harness (flat, stage 2): the triangle's one normal from the student's
// face_normal(a, b, c, n_a, n_b, n_c).
in vec3 v_normal[];
#include "face_normal.glsl"
