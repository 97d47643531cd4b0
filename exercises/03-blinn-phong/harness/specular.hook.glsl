#ifndef USE_BLINN
#error exercise 03 is the Blinn-Phong specular term (the half vector h): its scenes need render.specular = "blinn"
#endif
    color += specular_term(material_ks.rgb, I, N, L, V, shininess);
