// Correct, written another way: the angle from the axis compared with the cutoff in degrees (acos, not cos).
float attenuation(float kc, float kl, float kq, float d) {
    float denominator = kq * d * d + kl * d + kc;
    return 1.0 / denominator;
}

float spot_factor(vec3 l, vec3 a, float cutoff, float s) {
    float c = dot(-l, a);
    if (degrees(acos(clamp(c, -1.0, 1.0))) > cutoff) {
        return 0.0;
    }
    return pow(max(0.0, c), s);
}
