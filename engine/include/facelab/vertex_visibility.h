// Camera visibility of sparse surface points (landmarks, keypoints, pins; DESIGN.md §5): a ray from the
// camera centre to the vertex on an Embree BVH of the deformed opaque mesh, refit per frame, skipping the
// triangles that contain the vertex and ending at t = 1 − 1e-4. Right on profiles, where back-face culling
// is wrong. The same BVH gives surface points their visibility toward the key light (its cast shadows).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace facelab {

struct Rig;

// Where the segment from the camera centre to a vertex ends, relative to its length: a point is never
// hidden by the surface it lies on.
constexpr float kVisibilityRayEnd = 1.0f - 1e-4f;

// The ids of the triangles that can hide a point, in increasing order: every triangle except those of the
// translucent regions (eyelashes, lacrimal_fluid, eye_blend, eye_occlusion). A rig without regions is
// opaque everywhere; regions given as vertex lists have no faces and exclude nothing.
std::vector<std::int32_t> opaque_triangles(const Rig& rig);

class VertexVisibility {
 public:
  // triangles: the mesh's triangle list (triangle_count × 3 vertex ids); occluders: the ids of the
  // triangles that can hide a point (opaque_triangles for a rig). Errors: an id out of range is kUsage.
  VertexVisibility(const std::vector<std::int32_t>& triangles, int vertex_count,
                   const std::vector<std::int32_t>& occluders);
  ~VertexVisibility();
  VertexVisibility(VertexVisibility&&) noexcept;
  VertexVisibility& operator=(VertexVisibility&&) noexcept;

  // New camera-space positions (vertex_count × 3): the first call builds the BVH, later calls refit it
  // (same topology, so no rebuild).
  void update(const std::vector<float>& camera_positions);
  // 1 for each vertex the camera sees, else 0. Needs update() first (else kUsage).
  std::vector<std::uint8_t> visible(const std::vector<int>& vertices) const;
  // Per surface point, 1 where a ray from it toward the unit camera-space `direction` (a key light's) leaves the
  // mesh, else 0: the point is in a cast shadow. points: 3 floats each; corners: the 3 vertex ids of the triangle
  // each lies on, whose triangles (those sharing a corner) cannot shadow it, as a vertex's cannot hide it: at
  // grazing angles float error would put their hits on the ray. A point whose own triangle faces away from the key
  // is shadowed by it, which the shading's max(0, n·d) already says. Needs update() first (else kUsage).
  std::vector<float> key_visibility(const std::vector<float>& points, const std::vector<std::int32_t>& corners,
                                    const std::array<float, 3>& direction) const;
  // The same for surface samples as a visibility buffer holds them: per sample a triangle id of `triangles` (< 0:
  // no surface, lit) and (b1, b2), the point interpolated on `camera_positions` (those of the last update()) as the
  // shading interpolates it (kernels/shared/shading.h), so that a shadow's edge is where the shading puts it.
  std::vector<float> key_visibility(const std::vector<float>& camera_positions,
                                    const std::vector<std::int32_t>& triangles,
                                    const std::vector<std::int32_t>& sample_triangles,
                                    const std::vector<float>& barycentrics,
                                    const std::array<float, 3>& direction) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Back-face test, for comparison: visible when the vertex normal faces the camera, n · (0 − X) > 0.
std::vector<std::uint8_t> visible_by_normal(const std::vector<float>& camera_positions,
                                            const std::vector<float>& camera_normals,
                                            const std::vector<int>& vertices);

}  // namespace facelab
