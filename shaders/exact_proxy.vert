#version 330 core
// The polygon an exact surface's rays are cast in: a polygon around the outline of the object's bounding sphere,
// or a triangle over the whole viewport (shading_lab/errorview/exact.py, proxy_polygon), in normalized device
// coordinates, on the far plane (depth 1). exact.frag does the work, and fewer pixels outside the surface cast a
// ray than in its bounding box; mode_cover.frag uses the same polygons with the depth test '>' against the mode's
// depth buffer (the mode's mesh lies inside its bounding sphere too).

in vec2 in_ndc;

void main() {
    gl_Position = vec4(in_ndc, 1.0, 1.0);
}
