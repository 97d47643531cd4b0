#version 330 core
// The box of the window's cached ImGui layer (shading_lab/window/imgui_gl.py) as two triangles in normalized device
// coordinates: llvmpipe fills a rectangle faster than a full-screen triangle cut down by a scissor.

in vec2 in_ndc;

void main() {
    gl_Position = vec4(in_ndc, 0.0, 1.0);
}
