#version 330 core
// Dear ImGui's draw lists (the window's panel, HUD, labels and light markers): 2D positions in window
// pixels (y down), mapped to clip space by the orthographic projection of the Panel block.

layout(std140) uniform Panel {
    mat4 pixels_to_clip;
};

in vec2 in_position;
in vec2 in_uv;
in vec4 in_color;

out vec2 uv;
out vec4 color;

void main() {
    uv = in_uv;
    color = in_color;
    gl_Position = pixels_to_clip * vec4(in_position, 0.0, 1.0);
}
