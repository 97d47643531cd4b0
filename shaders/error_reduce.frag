#version 330 core
// Adds up the error map's per-pixel figures (error_pixel.glsl) over one tile of settings.w x settings.w pixels:
// x: the sum of the squares, y: the max of |d| (NO_FIGURE where nothing is compared), z: the pixels both cover,
// w: the pixels exactly one covers. The live view reads back only these tiles.
#include "error_pixel.glsl"

uniform sampler2D figures_image;

layout(location = 0) out vec4 tile_figures;

void main() {
    int side = int(settings.w);
    ivec2 size = textureSize(figures_image, 0);
    ivec2 first = ivec2(gl_FragCoord.xy) * side;
    ivec2 last = min(first + side, size);
    vec4 total = vec4(0.0, NO_FIGURE, 0.0, 0.0);
    for (int y = first.y; y < last.y; ++y) {
        for (int x = first.x; x < last.x; ++x) {
            vec2 f = texelFetch(figures_image, ivec2(x, y), 0).xy;
            bool compared = f.y >= 0.0;
            total += vec4(max(f.x, 0.0), 0.0, compared ? 1.0 : 0.0, f.x < 0.0 ? 1.0 : 0.0);
            total.y = max(total.y, f.y);
        }
    }
    tile_figures = total;
}
