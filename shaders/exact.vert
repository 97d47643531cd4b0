#version 330 core
// The exact surfaces, stage 1: one triangle that covers the whole viewport; the fragment stage casts the rays.

void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2), float((gl_VertexID & 2) << 1)) - 1.0;
    gl_Position = vec4(corner, 0.0, 1.0);
}
