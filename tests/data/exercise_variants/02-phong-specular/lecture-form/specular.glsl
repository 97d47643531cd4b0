// Correct, written another way: the lecture's r = -l + 2(l.n)n, and the guard around the term.
vec3 reflection_vector(vec3 n, vec3 l) {
    return -l + 2.0 * dot(l, n) * n;
}

vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    if (dot(l, n) > 0.0) {
        vec3 r = reflection_vector(n, l);
        return ks * I * pow(max(dot(r, e), 0.0), p);
    }
    return vec3(0.0);
}
