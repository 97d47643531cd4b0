#version 330 core
// One triangle that covers the whole viewport, on the far plane (depth 1): the fragment stage does the work
// (error_map.frag compares two images, error_reduce.frag adds up tiles, panel_image.frag copies an image). The
// same triangle is exact.py's FULL_SCREEN proxy, drawn through exact_proxy.vert.

// `viewport_uv` runs from 0 to 1 across the viewport, for a pass that must not depend on gl_FragCoord.

out vec2 viewport_uv;

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    viewport_uv = corner * 0.5 + 0.5;
    gl_Position = vec4(corner, 1.0, 1.0);
}
