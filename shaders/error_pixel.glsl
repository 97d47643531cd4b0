// One pixel of the error map, shared by error_map.frag (two images), exact.frag's ERROR_MAP variant (the exact
// surface computed in place) and error_reduce.frag. The definition is shading_lab/metrics.py's
// signed_difference_8bit: displayed values clamp(R, 0, 1)^(1/gamma), the difference in 8-bit levels, unrounded.

layout(std140) uniform ErrorView {
    vec4 settings;              // x: |d| at the top of the colour scale (8-bit levels), y: 1/gamma (1 without),
                                // z: sentinel (the clear value of images without a surface), w: reduction tile side
    vec4 background_color;      // neither image covers
    vec4 mode_only_color;       // silhouette mismatch: only the mode covers
    vec4 target_only_color;     // silhouette mismatch: only the target covers
};

uniform sampler2D mode_image;
uniform sampler2D mode_depth;    // the mode's depth (cleared to 1: the far plane), where its colour is not cleared
uniform sampler2D colour_scale;  // LEVELS x 1, RGBA8

const float LEVELS_8BIT = 255.0;

vec3 displayed(vec3 radiance) {
    vec3 clamped = clamp(radiance, 0.0, 1.0);
    if (settings.y != 1.0) {
        clamped = pow(clamped, vec3(settings.y));
    }
    return clamped;
}

// The mode's value at this pixel (meaningful where mode_covers).
vec3 mode_value() {
    return texelFetch(mode_image, ivec2(gl_FragCoord.xy), 0).rgb;
}

// Whether the mode drew this pixel, from its depth: the live map clears only the mode's depth (a float32 colour
// clear costs llvmpipe several times more), as mode_cover.frag's depth test decides it too.
bool mode_covers() {
    return texelFetch(mode_depth, ivec2(gl_FragCoord.xy), 0).r < 1.0;
}

// heatmap: the pixel's colour; figures (two channels, so that clearing, writing and adding them up moves half the
// bytes): where both cover, x: the sum over R, G, B of d^2 and y: max |d| (both >= 0); where exactly one covers,
// NO_FIGURE twice; where neither does, (0, NO_FIGURE), the value the figures are cleared to.
const float NO_FIGURE = -1.0;

void error_pixel(vec3 a, bool in_a, vec3 b, bool in_b, out vec4 heatmap, out vec4 figures) {
    if (in_a && in_b) {
        vec3 d = (displayed(a) - displayed(b)) * LEVELS_8BIT;
        float largest = max(abs(d.r), max(abs(d.g), abs(d.b)));
        int levels = textureSize(colour_scale, 0).x;
        int index = int(round(clamp(largest / settings.x, 0.0, 1.0) * float(levels - 1)));
        heatmap = texelFetch(colour_scale, ivec2(index, 0), 0);
        figures = vec4(dot(d, d), largest, 0.0, 0.0);
    } else {
        heatmap = in_a ? mode_only_color : (in_b ? target_only_color : background_color);
        figures = vec4(in_a || in_b ? NO_FIGURE : 0.0, NO_FIGURE, 0.0, 0.0);
    }
}
