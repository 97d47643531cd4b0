// Exercise 06's harness (flat, stage 1): the mesh's vertex normals beside the positions, so the face-normal
// function sees what a flat shader has at hand (and could wrongly use).
layout(location = 1) in vec3 in_normal;
out vec3 v_normal;
