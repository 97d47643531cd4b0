// Exercise 01: the ambient and diffuse terms of  R = ka Ia + sum_i kd I_i max(0, n.l_i).

// The ambient term ka Ia: light reflected from the surroundings, the same at every point of the surface.
vec3 ambient_term(vec3 ka, vec3 Ia) {
    // TODO: ka Ia (per RGB channel)
    return vec3(0.0);
}

// Lambert's cosine law, kd I max(0, n.l): n is the unit surface normal, l the unit vector towards the light,
// I the light's intensity. What if cos(theta) = n.l is negative?
vec3 diffuse_term(vec3 kd, vec3 I, vec3 n, vec3 l) {
    // TODO: kd I max(0, n.l)
    return vec3(0.0);
}
