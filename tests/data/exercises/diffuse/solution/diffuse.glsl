// Lambert's diffuse term of one light: kd·I·max(0, n·l), with n and l unit vectors in eye space.
vec3 diffuse_term(vec3 kd, vec3 I, vec3 N, vec3 L) {
    return kd * I * max(0.0, dot(N, L));
}
