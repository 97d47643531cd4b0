// Correct, written another way: the denominator in Horner's form, and the cone as a step().
float attenuation(float kc, float kl, float kq, float d) {
    return 1.0 / (kc + d * (kl + d * kq));
}

float spot_factor(vec3 l, vec3 a, float cutoff, float s) {
    float c = dot(a, -l);
    return step(cos(cutoff * 3.14159265358979 / 180.0), c) * pow(max(c, 0.0), s);
}
