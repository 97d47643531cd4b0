#version 330 core
// The window's cached ImGui layer (premultiplied colour, shading_lab/window/imgui_gl.py), copied texel for texel
// and composited over the scene with (ONE, ONE_MINUS_SRC_ALPHA), inside the layer's box (a scissor).

uniform sampler2D layer;

layout(location = 0) out vec4 frag_color;

void main() {
    frag_color = texelFetch(layer, ivec2(gl_FragCoord.xy), 0);
}
