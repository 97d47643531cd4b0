// Correct, written another way: the cross product's components written out, and -(y x x) for x x y.
vec3 face_normal(vec3 a, vec3 b, vec3 c, vec3 n_a, vec3 n_b, vec3 n_c) {
    vec3 u = b - a;
    vec3 v = c - a;
    vec3 n = vec3(u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x);
    vec3 same = -cross(v, u);
    return normalize(0.5 * (n + same));
}
