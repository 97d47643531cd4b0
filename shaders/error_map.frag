#version 330 core
// The error map of two images drawn on the clear value `sentinel` (no shading is negative), pixel by pixel: the
// live view against per-pixel Phong. Against the exact surface, exact.frag's ERROR_MAP variant does this in place.
#include "error_pixel.glsl"

uniform sampler2D target_image;

layout(location = 0) out vec4 heatmap;
layout(location = 1) out vec4 figures;

void main() {
    vec3 a = mode_value();
    vec3 b = texelFetch(target_image, ivec2(gl_FragCoord.xy), 0).rgb;
    error_pixel(a, has_surface(a), b, has_surface(b), heatmap, figures);
}
