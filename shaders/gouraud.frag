#version 330 core

in vec3 v_color;
#ifdef TWO_SIDED
in vec3 v_color_back;
#endif
// exercise-hook: gouraud-pixel-inputs

layout(location = 0) out vec4 frag_color;

void main() {
    // exercise-hook: gouraud-pixel begin
#ifdef TWO_SIDED
    frag_color = vec4(gl_FrontFacing ? v_color : v_color_back, 1.0);
#else
    frag_color = vec4(v_color, 1.0);
#endif
    // exercise-hook: gouraud-pixel end
}
