#version 330 core
// The error map of two images, pixel by pixel: the live view against per-pixel Phong. Each image's depth says where
// it covers (cleared to 1, the far plane, where its colour is not cleared), as mode_covers reads the mode's.
// Against the exact surface, exact.frag's ERROR_MAP variant does this in place.
#include "error_pixel.glsl"

uniform sampler2D target_image;
uniform sampler2D target_depth;

layout(location = 0) out vec4 heatmap;
layout(location = 1) out vec4 figures;

void main() {
    ivec2 at = ivec2(gl_FragCoord.xy);
    vec3 b = texelFetch(target_image, at, 0).rgb;
    error_pixel(mode_value(), mode_covers(), b, texelFetch(target_depth, at, 0).r < 1.0, heatmap, figures);
}
