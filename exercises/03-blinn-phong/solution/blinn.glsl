// Exercise 03: the Blinn-Phong specular term ks I max(0, n.h)^p, with the half vector h in place of Phong's r.

// e: the unit vector from the surface point P towards the eye. Lighting is done in eye space: the eye is at the origin.
vec3 eye_vector(vec3 P) {
    return normalize(-P);
}

// h = (l + e) / |l + e|: the unit vector halfway between the direction to the light l and to the eye e.
vec3 half_vector(vec3 l, vec3 e) {
    return normalize(l + e);
}

// ks I max(0, n.h)^p, and 0 where n.l <= 0 (a light behind the surface makes no highlight).
vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    if (dot(n, l) <= 0.0) {
        return vec3(0.0);
    }
    vec3 h = half_vector(l, e);
    float n_dot_h = dot(n, h);
    return ks * I * pow(max(0.0, n_dot_h), p);
}
