#version 330 core
// The pixels the mode covers, before the exact surfaces are measured: drawn on the far plane with the depth test
// '>' against the mode's own depth buffer, so it runs only where the mode has a surface, and marks each as
// covered by the mode alone. exact.frag's ERROR_MAP variant then overwrites the pixels the exact surface covers.
#include "error_pixel.glsl"

layout(location = 0) out vec4 heatmap;
layout(location = 1) out vec4 figures;

void main() {
    error_pixel(vec3(0.0), true, vec3(0.0), false, heatmap, figures);
}
