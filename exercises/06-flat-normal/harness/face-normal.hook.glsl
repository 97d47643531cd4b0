    vec3 N = face_normal(v_eye[0], v_eye[1], v_eye[2], v_normal[0], v_normal[1], v_normal[2]);
