#version 330 core
// One triangle that covers the whole viewport: the fragment stage does the work (exact.frag casts rays, error_map.frag
// compares two images).

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(corner, 0.0, 1.0);
}
