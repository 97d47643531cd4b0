// The test exercise's harness: shaders/lighting.glsl with the diffuse term taken from diffuse.glsl.
#include "diffuse.glsl"
