#ifdef USE_BLINN
#error exercise 02 is Phong's specular term (the reflection vector r): its scenes need render.specular = "phong"
#endif
    color += specular_term(material_ks.rgb, I, N, L, V, shininess);
