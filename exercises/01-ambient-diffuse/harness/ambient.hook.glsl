    return ambient_term(material_ka.rgb, ambient_light.rgb);
