#version 330 core
// Vertex colour times the font atlas (or another ImGui texture); blended over the scene.

uniform sampler2D atlas;

in vec2 uv;
in vec4 color;

layout(location = 0) out vec4 frag_color;

void main() {
    frag_color = color * texture(atlas, uv);
}
