// Exercise 02's harness: shaders/lighting.glsl with its specular term taken from the student's specular.glsl,
// specular_term(ks, I, n, l, e, p) (Phong's model only: a scene with specular = "blinn" is refused).
#include "specular.glsl"
