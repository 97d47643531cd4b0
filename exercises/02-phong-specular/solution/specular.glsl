// Exercise 02: Phong's specular term of  R = ... + sum_i ks I_i max(0, e.r_i)^p.

// r = 2(n.l)n - l: the direction the light's l is reflected to about the unit normal n
// (the angle of incidence equals the angle of reflection).
vec3 reflection_vector(vec3 n, vec3 l) {
    return 2.0 * dot(n, l) * n - l;
}

// ks I max(0, e.r)^p: e is the unit vector towards the eye, p the Phong exponent.
// It is 0 where n.l <= 0: a light behind the surface makes no highlight.
vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    if (dot(n, l) <= 0.0) {
        return vec3(0.0);
    }
    vec3 r = reflection_vector(n, l);
    float e_dot_r = dot(e, r);
    return ks * I * pow(max(0.0, e_dot_r), p);
}
