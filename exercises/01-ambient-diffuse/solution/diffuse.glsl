// Exercise 01: the ambient and diffuse terms of  R = ka Ia + sum_i kd I_i max(0, n.l_i).

// The ambient term ka Ia: light reflected from the surroundings, the same at every point of the surface.
vec3 ambient_term(vec3 ka, vec3 Ia) {
    return ka * Ia;
}

// Lambert's cosine law, kd I max(0, n.l): n is the unit surface normal, l the unit vector towards the light,
// I the light's intensity. Where cos(theta) = n.l is negative the light is behind the surface.
vec3 diffuse_term(vec3 kd, vec3 I, vec3 n, vec3 l) {
    float n_dot_l = dot(n, l);
    return kd * I * max(0.0, n_dot_l);
}
