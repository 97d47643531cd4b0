#version 330 core
// One triangle that covers the whole viewport, on the far plane (depth 1): the fragment stage does the work
// (error_map.frag compares two images, error_reduce.frag adds up tiles, panel_image.frag copies an image). The
// same triangle is exact.py's FULL_SCREEN proxy, drawn through exact_proxy.vert.

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(corner, 1.0, 1.0);
}
