// Exercise 03: the Blinn-Phong specular term ks I max(0, n.h)^p, with the half vector h in place of Phong's r.

// e: the unit vector from the surface point P towards the eye. Lighting is done in eye space: the eye is at the origin.
vec3 eye_vector(vec3 P) {
    // TODO: e
    return vec3(0.0);
}

// h = (l + e) / |l + e|: the unit vector halfway between the direction to the light l and to the eye e.
vec3 half_vector(vec3 l, vec3 e) {
    // TODO: h
    return vec3(0.0);
}

// ks I max(0, n.h)^p, and 0 where n.l <= 0 (a light behind the surface makes no highlight).
vec3 specular_term(vec3 ks, vec3 I, vec3 n, vec3 l, vec3 e, float p) {
    // TODO: 0 where n.l <= 0, else ks I max(0, n.h)^p with h = half_vector(l, e)
    return vec3(0.0);
}
