#version 330 core
// Phong shading: renormalize the interpolated normal and light every pixel.
#include "lighting.glsl"

in vec3 v_eye;
in vec3 v_normal;
// exercise-hook: phong-pixel-inputs

layout(location = 0) out vec4 frag_color;

void main() {
    // exercise-hook: phong-pixel begin
    vec3 N = safe_normalize(v_normal);
#ifdef TWO_SIDED
    if (!gl_FrontFacing) {
        N = -N;
    }
#endif
    frag_color = vec4(shade(v_eye, N, safe_normalize(-v_eye)), 1.0);
    // exercise-hook: phong-pixel end
}
