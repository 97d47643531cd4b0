// Correct, written another way: GLSL's reflect(I, N) = I - 2 dot(N, I) N takes the incident direction, -l.
vec3 reflection_vector(vec3 n, vec3 l) {
    return reflect(-l, n);
}

vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    float n_dot_l = dot(n, l);
    float cosine = clamp(dot(reflection_vector(n, l), e), 0.0, 1.0);
    return n_dot_l > 0.0 ? pow(cosine, p) * I * ks : vec3(0.0);
}
