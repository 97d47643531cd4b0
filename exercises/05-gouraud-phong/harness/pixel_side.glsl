// Exercise 05's harness, stage 2 of both modes: the interpolated colour c and normal n as this pixel's side of the
// surface sees them (a back face of a two-sided object has its own colour and the normal -n).
vec3 side_color() {
#ifdef TWO_SIDED
    return gl_FrontFacing ? v_color : v_color_back;
#else
    return v_color;
#endif
}

vec3 side_normal() {
#ifdef TWO_SIDED
    return gl_FrontFacing ? v_normal : -v_normal;
#else
    return v_normal;
#endif
}
