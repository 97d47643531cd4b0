#version 330 core
// Flat shading, stage 1: only positions; the geometry shader lights each triangle once.
#include "blocks.glsl"

layout(location = 0) in vec3 in_position;
// exercise-hook: flat-vertex-inputs

out vec3 v_eye;

void main() {
    vec4 eye = modelview * vec4(in_position, 1.0);
    v_eye = eye.xyz;
    // exercise-hook: flat-vertex
    gl_Position = projection * eye;
}
