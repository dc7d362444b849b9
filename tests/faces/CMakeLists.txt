# Tests of the faces module (plugin host, landmark files, tracks).
