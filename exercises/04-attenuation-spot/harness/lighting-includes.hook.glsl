// Exercise 04's harness: shaders/lighting.glsl with the attenuation and the spot factor taken from the student's
// lights.glsl, attenuation(kc, kl, kq, d) and spot_factor(l, a, cutoff, s) (the cutoff handed over in degrees,
// as scene files write it).
#include "lights.glsl"
