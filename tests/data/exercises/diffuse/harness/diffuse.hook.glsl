    color += diffuse_term(material_kd.rgb, I, N, L);
