    vec3 n = mat3(normal_matrix) * in_normal;
    v_normal = n;
    v_color = phong_vertex(eye.xyz, n);
#ifdef TWO_SIDED
    v_color_back = phong_vertex(eye.xyz, -n);
#endif
