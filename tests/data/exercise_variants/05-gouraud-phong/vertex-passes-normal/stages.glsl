// Correct, written another way: Phong's vertex stage returns something that phong_pixel ignores.
vec3 gouraud_vertex(vec3 P, vec3 n) {
    vec3 e = normalize(-P);
    return clamp(shade(P, normalize(n), e), vec3(0.0), vec3(1.0));
}

vec3 gouraud_pixel(vec3 c, vec3 P, vec3 n) {
    vec3 interpolated = c;
    return interpolated;
}

vec3 phong_vertex(vec3 P, vec3 n) {
    return normalize(n);
}

vec3 phong_pixel(vec3 c, vec3 P, vec3 n) {
    vec3 unit_n = normalize(n);
    return shade(P, unit_n, normalize(-P));
}
