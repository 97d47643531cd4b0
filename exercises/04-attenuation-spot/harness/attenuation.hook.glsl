    return attenuation(k.x, k.y, k.z, d);
