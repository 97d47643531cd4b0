    V = eye_vector(P);  // the student's e, in place of the stage's
