// Exercise 05: where the model is evaluated. shade(P, n, e) is the whole illumination model R at the eye-space
// point P with unit normal n and unit vector e towards the eye (the eye is at the origin of eye space).
// Each *_vertex function runs once per vertex; what it returns is interpolated across the triangle (barycentric
// coordinates) and arrives in the matching *_pixel function as c, beside the interpolated P and n.

// Gouraud, per vertex: R at the vertex with its vertex normal, clamped to [0, 1] like OpenGL's fixed pipeline.
vec3 gouraud_vertex(vec3 P, vec3 n) {
    return clamp(shade(P, normalize(n), normalize(-P)), 0.0, 1.0);
}

// Gouraud, per pixel: the colour interpolated from the vertices.
vec3 gouraud_pixel(vec3 c, vec3 P, vec3 n) {
    return c;
}

// Phong, per vertex: nothing is lit here (what this returns reaches phong_pixel as c).
vec3 phong_vertex(vec3 P, vec3 n) {
    return vec3(0.0);
}

// Phong, per pixel: R with the interpolated normal, renormalized (interpolation shortens it).
vec3 phong_pixel(vec3 c, vec3 P, vec3 n) {
    return shade(P, normalize(n), normalize(-P));
}
