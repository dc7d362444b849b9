// Per-vertex normals of a deformed mesh (DESIGN.md §5): the area-weighted sum of the incident triangles'
// normals, gathered per vertex over a fixed vertex→triangle list (never a float scatter: PoCL has no float
// atomics and CAS-loop adds are order-dependent), on the device and in the C++ twin.
#pragma once

#include <cstdint>
#include <vector>

#include "facelab/compute.h"

namespace facelab {

// Compressed rows: the triangles incident to vertex v are triangles[offsets[v] .. offsets[v+1]), in
// increasing id order (the summation order the kernel and twin share).
struct VertexTriangles {
  std::vector<std::int32_t> offsets;    // vertex_count + 1
  std::vector<std::int32_t> triangles;
};

// Built from a triangle list (triangle_count × 3 vertex ids), optionally restricted to a subset of triangle
// ids (e.g. only opaque regions); vertices on no listed triangle get an empty row (normal 0). A vertex id or
// subset entry out of range is Error(kValidation).
VertexTriangles build_vertex_triangles(const std::vector<std::int32_t>& triangles, int vertex_count,
                                       const std::vector<std::int32_t>& triangle_subset = {});

class NormalsKernel {
 public:
  NormalsKernel(compute::Context& context, const std::vector<std::int32_t>& triangles, int vertex_count,
                const VertexTriangles& adjacency);
  // positions: vertex_count × 3 floats on the device (any space; normals come out in the same space).
  // Runs the kernel and waits for it.
  void compute(const cl::Buffer& positions);
  const cl::Buffer& normals() const { return normals_; }  // vertex_count × 3, unit length (0 if empty)
  const cl::Buffer& lengths() const { return lengths_; }  // vertex_count: |Σ cross products| before normalising
  std::vector<float> read() const;
  double last_kernel_ms() const { return last_kernel_ms_; }

 private:
  compute::Context& context_;
  int vertex_count_;
  cl::Buffer triangles_, offsets_, incident_, normals_, lengths_;
  cl::Kernel kernel_;
  double last_kernel_ms_ = 0;
};

std::vector<float> compute_normals_twin(const std::vector<float>& positions,
                                        const std::vector<std::int32_t>& triangles,
                                        const VertexTriangles& adjacency);

}  // namespace facelab
