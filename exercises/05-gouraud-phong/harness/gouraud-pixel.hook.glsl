    frag_color = vec4(gouraud_pixel(side_color(), v_eye, side_normal()), 1.0);
