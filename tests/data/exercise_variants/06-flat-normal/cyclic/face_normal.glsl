// Correct, written another way: (c - b) x (a - b), the same vector as (b - a) x (c - a) (a cyclic permutation).
vec3 face_normal(vec3 a, vec3 b, vec3 c, vec3 n_a, vec3 n_b, vec3 n_c) {
    return normalize(cross(c - b, a - b));
}
