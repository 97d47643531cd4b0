#version 330 core
// One triangle that covers the whole viewport, on the far plane (depth 1): the fragment stage does the work
// (error_map.frag compares two images, error_reduce.frag adds up tiles), and with the depth test '>' against a
// drawn image's depth buffer it reaches exactly the pixels that image covers (mode_cover.frag).

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(corner, 1.0, 1.0);
}
