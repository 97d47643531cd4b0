// Correct, written another way: clamp(n.l, 0, 1) in place of max(0, n.l) (n and l are unit vectors, so n.l <= 1).
vec3 ambient_term(vec3 ka, vec3 Ia) {
    return Ia * ka;
}

vec3 diffuse_term(vec3 kd, vec3 I, vec3 n, vec3 l) {
    return kd * I * clamp(dot(n, l), 0.0, 1.0);
}
