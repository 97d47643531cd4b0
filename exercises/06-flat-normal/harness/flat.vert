#version 330 core
// Exercise 06's harness (flat, stage 1): positions, and the mesh's vertex normals beside them, so the face-normal
// function sees what a flat shader has at hand (and could wrongly use).
#include "blocks.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

out vec3 v_eye;
out vec3 v_normal;

void main() {
    vec4 eye = modelview * vec4(in_position, 1.0);
    v_eye = eye.xyz;
    v_normal = mat3(normal_matrix) * in_normal;
    gl_Position = projection * eye;
}
