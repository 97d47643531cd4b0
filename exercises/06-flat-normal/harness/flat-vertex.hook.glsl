    v_normal = mat3(normal_matrix) * in_normal;
