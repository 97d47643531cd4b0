// Exercise 01's harness: shaders/lighting.glsl with its ambient and diffuse terms taken from the student's
// diffuse.glsl, ambient_term(ka, Ia) and diffuse_term(kd, I, n, l).
#include "diffuse.glsl"
