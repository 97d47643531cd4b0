// Exercise 04: point-light attenuation and the spotlight's cone, the factors att_i and spot_i of
//   R = ka Ia + sum_i att_i spot_i [kd I_i max(0, n.l_i) + ks I_i max(0, e.r_i)^p].

// att = 1 / (kc + kl d + kq d^2): a point light's intensity falls off with the distance d to the surface point.
float attenuation(float kc, float kl, float kq, float d) {
    // TODO: att
    return 0.0;
}

// The spotlight's cone. l is the unit vector from the surface point towards the light, a the unit axis the spot
// points along, so c = -l.a is the cosine of the angle between the axis and the ray from the light to the point.
// spot = 0 outside the cone (that angle beyond cutoff, the cone's half-angle in degrees), max(0, c)^s inside.
float spot_factor(vec3 l, vec3 a, float cutoff, float s) {
    // TODO: spot
    return 0.0;
}
