#version 330 core
// The error map on the GPU, for the live view: the mode's image against its target, both drawn on the clear value
// `sentinel` (no shading is negative), pixel by pixel. The same definition as shading_lab/study/metrics.py
// (signed_difference_8bit): displayed values clamp(R, 0, 1)^(1/gamma), the difference in 8-bit levels, unrounded.

layout(std140) uniform ErrorView {
    vec4 settings;              // x: |d| at the top of the colour scale (8-bit levels), y: 1/gamma (1 without), z: sentinel
    vec4 background_color;      // neither image covers
    vec4 mode_only_color;       // silhouette mismatch: only the mode covers
    vec4 target_only_color;     // silhouette mismatch: only the target covers
};

uniform sampler2D mode_image;
uniform sampler2D target_image;
uniform sampler2D colour_scale;  // LEVELS x 1, RGBA8

const float LEVELS_8BIT = 255.0;

layout(location = 0) out vec4 heatmap;
layout(location = 1) out vec4 figures;  // x: sum over R, G, B of d^2, y: max |d|, z: 1 where both cover, w: 1 where one does

vec3 displayed(vec3 radiance) {
    vec3 clamped = clamp(radiance, 0.0, 1.0);
    return settings.y == 1.0 ? clamped : pow(clamped, vec3(settings.y));
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec3 a = texelFetch(mode_image, pixel, 0).rgb;
    vec3 b = texelFetch(target_image, pixel, 0).rgb;
    bool in_a = a != vec3(settings.z);
    bool in_b = b != vec3(settings.z);
    if (in_a && in_b) {
        vec3 d = (displayed(a) - displayed(b)) * LEVELS_8BIT;
        float largest = max(abs(d.r), max(abs(d.g), abs(d.b)));
        int levels = textureSize(colour_scale, 0).x;
        int index = int(round(clamp(largest / settings.x, 0.0, 1.0) * float(levels - 1)));
        heatmap = texelFetch(colour_scale, ivec2(index, 0), 0);
        figures = vec4(dot(d, d), largest, 1.0, 0.0);
    } else {
        heatmap = in_a ? mode_only_color : (in_b ? target_only_color : background_color);
        figures = vec4(0.0, 0.0, 0.0, in_a || in_b ? 1.0 : 0.0);
    }
}
