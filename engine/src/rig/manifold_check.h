// The neutral's halfedge check: which faces cannot belong to a manifold mesh (OpenMesh, kept out of every
// header), since area-weighted vertex normals and silhouette tests silently go wrong around them.
#pragma once

#include "obj_reader.h"

namespace facelab::rig_obj {

struct ManifoldReport {
  int rejected_faces = 0;   // faces OpenMesh refuses: non-manifold edges/vertices, or a repeated corner
  int first_rejected = -1;  // the first one's OBJ face index
};

ManifoldReport check_manifold(const ObjMesh& mesh);

}  // namespace facelab::rig_obj
