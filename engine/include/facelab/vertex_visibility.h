// Camera visibility of sparse surface points (landmarks, keypoints, pins; DESIGN.md §5): a ray from the
// camera centre to the vertex on an Embree BVH of the deformed opaque mesh, refit per frame, skipping the
// triangles that contain the vertex and ending at t = 1 − 1e-4. Right on profiles, where back-face culling
// is wrong.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace facelab {

class VertexVisibility {
 public:
  // triangles: the mesh's triangle list (triangle_count × 3 vertex ids); occluders: the ids of the
  // triangles that can hide a point (opaque regions; not lashes or eye cards).
  VertexVisibility(const std::vector<std::int32_t>& triangles, int vertex_count,
                   const std::vector<std::int32_t>& occluders);
  ~VertexVisibility();
  VertexVisibility(VertexVisibility&&) noexcept;
  VertexVisibility& operator=(VertexVisibility&&) noexcept;

  // New camera-space positions (vertex_count × 3): refits the BVH (the first call builds it).
  void update(const std::vector<float>& camera_positions);
  // 1 for each vertex the camera sees, else 0.
  std::vector<std::uint8_t> visible(const std::vector<int>& vertices) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Back-face test for comparison: visible when the area-weighted vertex normal faces the camera.
std::vector<std::uint8_t> visible_by_normal(const std::vector<float>& camera_positions,
                                            const std::vector<float>& camera_normals,
                                            const std::vector<int>& vertices);

}  // namespace facelab
