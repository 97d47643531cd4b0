        float spot = spot_factor(L, spot_lights[i].axis.xyz, spot_lights[i].cone.z, spot_lights[i].cone.y);
