// Correct, written another way: the terms in another order, l.n for n.l, and an early return.
vec3 ambient_term(vec3 ka, vec3 Ia) {
    return vec3(ka.r * Ia.r, ka.g * Ia.g, ka.b * Ia.b);
}

vec3 diffuse_term(vec3 kd, vec3 I, vec3 n, vec3 l) {
    float cos_theta = dot(l, n);
    if (cos_theta < 0.0) {
        return vec3(0.0);
    }
    return cos_theta * I * kd;
}
