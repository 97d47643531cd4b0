// Correct, written another way: vectors divided by their lengths instead of normalize().
vec3 eye_vector(vec3 P) {
    return -P / length(P);
}

vec3 half_vector(vec3 l, vec3 e) {
    vec3 s = l + e;
    return s / length(s);
}

vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    if (dot(l, n) > 0.0) {
        return ks * I * pow(max(dot(half_vector(l, e), n), 0.0), p);
    }
    return vec3(0.0);
}
