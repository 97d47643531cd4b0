#version 330 core
// Phong shading, stage 1: carry eye-space position and normal to every pixel.
#include "blocks.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

out vec3 v_eye;
out vec3 v_normal;
// exercise-hook: phong-vertex-outputs

void main() {
    vec4 eye = modelview * vec4(in_position, 1.0);
    v_eye = eye.xyz;
    // exercise-hook: phong-vertex begin
    v_normal = mat3(normal_matrix) * in_normal;
    // exercise-hook: phong-vertex end
    gl_Position = projection * eye;
}
