// Exercise 03's harness: shaders/lighting.glsl with the eye vector and the specular term taken from the
// student's blinn.glsl, eye_vector(P) and specular_term(ks, I, n, l, e, p) (Blinn-Phong only: a scene with
// specular = "phong" is refused).
#include "blinn.glsl"
