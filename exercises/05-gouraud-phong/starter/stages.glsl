// Exercise 05: where the model is evaluated. shade(P, n, e) is the whole illumination model R at the eye-space
// point P with unit normal n and unit vector e towards the eye (the eye is at the origin of eye space).
// Each *_vertex function runs once per vertex; what it returns is interpolated across the triangle (barycentric
// coordinates) and arrives in the matching *_pixel function as c, beside the interpolated P and n.

// Gouraud, per vertex: compute shading at each vertex using the vertex normal.
vec3 gouraud_vertex(vec3 P, vec3 n) {
    // TODO
    return vec3(0.0);
}

// Gouraud, per pixel: interpolate across the triangle.
vec3 gouraud_pixel(vec3 c, vec3 P, vec3 n) {
    // TODO
    return vec3(0.0);
}

// Phong, per vertex: interpolate surface normals, not intensities.
vec3 phong_vertex(vec3 P, vec3 n) {
    // TODO
    return vec3(0.0);
}

// Phong, per pixel: compute shading at each pixel.
vec3 phong_pixel(vec3 c, vec3 P, vec3 n) {
    // TODO
    return vec3(0.0);
}
