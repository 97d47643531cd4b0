    vec3 n = mat3(normal_matrix) * in_normal;
    v_eye = eye.xyz;
    v_normal = n;
    v_color = gouraud_vertex(eye.xyz, n);
#ifdef TWO_SIDED
    v_color_back = gouraud_vertex(eye.xyz, -n);
#endif
