// Exercise 06: flat shading's one normal per triangle, n = a x b for two tangent vectors a and b of the face.

// The unit face normal of the triangle with eye-space corners a, b, c (counter-clockwise seen from outside):
// normalize((b - a) x (c - a)). n_a, n_b, n_c are the mesh's vertex normals at the corners: Gouraud and Phong
// use those; flat shading does not.
vec3 face_normal(vec3 a, vec3 b, vec3 c, vec3 n_a, vec3 n_b, vec3 n_c) {
    return normalize(cross(b - a, c - a));
}
