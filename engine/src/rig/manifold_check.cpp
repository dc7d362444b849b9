#include "manifold_check.h"

#include <OpenMesh/Core/Mesh/PolyConnectivity.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>

namespace facelab::rig_obj {

namespace {

// Connectivity alone: the check needs no positions.
using HalfedgeMesh = OpenMesh::PolyConnectivity;

// OpenMesh reports every refused face on its error stream; the rig reports them once, as a summary.
class SilencedOpenMeshErrors {
 public:
  SilencedOpenMeshErrors() : was_enabled_(omerr().is_enabled()) { omerr().disable(); }
  ~SilencedOpenMeshErrors() {
    if (was_enabled_) omerr().enable();
  }
  SilencedOpenMeshErrors(const SilencedOpenMeshErrors&) = delete;
  SilencedOpenMeshErrors& operator=(const SilencedOpenMeshErrors&) = delete;

 private:
  bool was_enabled_;
};

}  // namespace

ManifoldReport check_manifold(const ObjMesh& mesh) {
  const SilencedOpenMeshErrors silenced;
  HalfedgeMesh halfedges;
  halfedges.reserve(mesh.vertex_count(), mesh.corner_vertices.size(), mesh.face_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) halfedges.new_vertex();
  ManifoldReport report;
  std::vector<OpenMesh::VertexHandle> corners, sorted;
  for (int f = 0; f < mesh.face_count(); ++f) {
    corners.clear();
    for (int c = mesh.face_starts[f]; c < mesh.face_starts[f + 1]; ++c)
      corners.emplace_back(mesh.corner_vertices[c]);
    sorted = corners;
    std::sort(sorted.begin(), sorted.end());
    const bool repeated = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
    if (repeated || !halfedges.add_face(corners).is_valid()) {
      if (report.rejected_faces++ == 0) report.first_rejected = f;
    }
  }
  return report;
}

}  // namespace facelab::rig_obj
