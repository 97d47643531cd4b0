// Correct, written another way: e = normalize(vec3(0) - P), a clamp, and the guard as a ternary.
vec3 eye_vector(vec3 P) {
    return normalize(vec3(0.0) - P);
}

vec3 half_vector(vec3 l, vec3 e) {
    return normalize(e + l);
}

vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    float n_dot_h = clamp(dot(n, half_vector(l, e)), 0.0, 1.0);
    return dot(n, l) <= 0.0 ? vec3(0.0) : I * ks * pow(n_dot_h, p);
}
