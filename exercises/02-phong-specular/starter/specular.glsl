// Exercise 02: Phong's specular term of  R = ... + sum_i ks I_i max(0, e.r_i)^p.

// r = 2(n.l)n - l: the direction the light's l is reflected to about the unit normal n
// (the angle of incidence equals the angle of reflection).
vec3 reflection_vector(vec3 n, vec3 l) {
    // TODO: r = 2(n.l)n - l
    return vec3(0.0);
}

// ks I max(0, e.r)^p: e is the unit vector towards the eye, p the Phong exponent.
// It is 0 where n.l <= 0: a light behind the surface makes no highlight.
vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    // TODO: 0 where n.l <= 0, else ks I max(0, e.r)^p with r = reflection_vector(n, l)
    return vec3(0.0);
}
