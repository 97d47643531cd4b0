#version 330 core
// The stability study's pow probe (shading_lab/study/stability/eps.py): a strip of 4 vertices covering the viewport.

void main() {
    gl_Position = vec4(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1), 0.0, 1.0);
}
