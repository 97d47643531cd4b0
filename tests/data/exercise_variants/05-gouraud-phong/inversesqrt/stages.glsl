// Correct, written another way: inversesqrt for the normalization, min/max for the clamp.
vec3 gouraud_vertex(vec3 P, vec3 n) {
    vec3 color = shade(P, n * inversesqrt(dot(n, n)), -P * inversesqrt(dot(P, P)));
    return min(max(color, vec3(0.0)), vec3(1.0));
}

vec3 gouraud_pixel(vec3 c, vec3 P, vec3 n) {
    return c;
}

vec3 phong_vertex(vec3 P, vec3 n) {
    return vec3(0.0);
}

vec3 phong_pixel(vec3 c, vec3 P, vec3 n) {
    return shade(P, n * inversesqrt(dot(n, n)), -P * inversesqrt(dot(P, P)));
}
