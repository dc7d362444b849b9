// The exact derivative of the vertex normals (facelab/normals.h) along each geometric column of a frame's
// column table (expression weights, identity modes), for the vertices that samples read, tabulated beside the
// vertex's own motion: the geometric part of a weights or identity row of the linearisation
// (kernels/normal_derivatives.cl), on the device and in the twin.
// `adjacency` must outlive the kernel.
#pragma once

#include <cstdint>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/linearize.h"
#include "facelab/normals.h"

namespace facelab {

class NormalDerivativesKernel {
 public:
  // `adjacency`: the rows the normals were computed with.
  NormalDerivativesKernel(compute::Context& context, const std::vector<std::int32_t>& triangles, int vertex_count,
                          const VertexTriangles& adjacency);

  // The vertices whose derivatives compute() makes (the others stay 0): those the samples read.
  void set_vertices(const std::vector<int>& vertices);
  const std::vector<int>& vertices() const { return vertices_list_; }

  // At the camera-space `positions` of the evaluation with rotation `pose` and its `normals` (computed from
  // them, with the same adjacency), along `table`'s columns through `deltas` (vertex_major_deltas(), `shapes`
  // per vertex). Runs the kernels and waits for them.
  void compute(const cl::Buffer& positions, const NormalsKernel& normals, const cl::Buffer& deltas, int shapes,
               const ColumnTable& table, const Pose& pose);
  // Per vertex and column its camera-space motion and its normal's derivative, in shared/linearize.h's layout
  // (fl_column_entry, vertex_count × 6 × fl_column_stride(table.count()) floats); defined for the listed vertices
  // only, the rows the samples read.
  const cl::Buffer& derivatives() const { return derivatives_; }
  double last_kernel_ms() const { return last_kernel_ms_; }

 private:
  compute::Context& context_;
  const VertexTriangles& adjacency_;
  int vertex_count_ = 0;
  std::vector<std::int32_t> triangles_host_;
  std::vector<int> vertices_list_, corner_list_;  // corners: of the listed vertices' incident triangles
  cl::Buffer triangles_, offsets_, incident_, vertices_, corner_list_buffer_, column_table_,
      column_coefficients_, geometric_blocks_, frame_, derivatives_;
  std::size_t derivatives_bytes_ = 0, column_table_bytes_ = 0, column_coefficients_bytes_ = 0,
              geometric_blocks_bytes_ = 0;
  cl::Kernel motion_kernel_, kernel_;
  double last_kernel_ms_ = 0;
};

// The twin, in the same order and layout (0 where the kernel's rows are undefined).
std::vector<float> normal_derivatives_twin(const std::vector<float>& positions,
                                           const std::vector<std::int32_t>& triangles,
                                           const VertexTriangles& adjacency, const std::vector<int>& vertices,
                                           const std::vector<float>& deltas, int shapes,
                                           const ColumnTable& table, const Pose& pose);

}  // namespace facelab
