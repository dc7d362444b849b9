// Putting meshes on the device for the rasteriser, and comparing two visibility buffers (kernel vs twin)
// with the tolerances the render tests hold them to.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ostream>
#include <vector>

#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/visibility_buffer.h"

namespace facelab::test {

constexpr double kBarycentricTolerance = 1e-5;
constexpr double kRelativeDepthTolerance = 1e-6;

template <typename T>
cl::Buffer device_copy(compute::Context& context, const std::vector<T>& values) {
  std::vector<T> padded = values.empty() ? std::vector<T>(1) : values;
  cl_int status = CL_SUCCESS;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, padded.size() * sizeof(T),
                    padded.data(), &status);
  compute::check(status, "uploading a test buffer");
  return buffer;
}

struct RasterDiff {
  long pixels = 0;
  long covered = 0;           // pixels with a triangle in the first buffer
  long different_ids = 0;
  double barycentrics = 0;    // max |difference|
  double relative_depth = 0;  // max |difference| / depth
  bool within_tolerance() const {
    return different_ids == 0 && barycentrics <= kBarycentricTolerance && relative_depth <= kRelativeDepthTolerance;
  }
};

inline std::ostream& operator<<(std::ostream& out, const RasterDiff& d) {
  return out << d.pixels << " pixels, " << d.covered << " covered: " << d.different_ids
             << " different ids, max |Δb| " << d.barycentrics << ", max |Δz|/z " << d.relative_depth;
}

inline RasterDiff compare(const VisibilityBuffer& a, const VisibilityBuffer& b) {
  RasterDiff d;
  d.pixels = static_cast<long>(a.triangle.size());
  if (a.triangle.size() != b.triangle.size()) {
    d.different_ids = std::max(d.pixels, static_cast<long>(b.triangle.size()));
    return d;
  }
  for (std::size_t i = 0; i < a.triangle.size(); ++i) {
    if (a.triangle[i] >= 0) ++d.covered;
    if (a.triangle[i] != b.triangle[i]) {
      ++d.different_ids;
      continue;
    }
    if (a.triangle[i] < 0) continue;
    for (int k = 0; k < 2; ++k)
      d.barycentrics = std::max(d.barycentrics, std::abs(double(a.barycentrics[2 * i + k]) - b.barycentrics[2 * i + k]));
    d.relative_depth = std::max(d.relative_depth, std::abs(double(a.depth[i]) - b.depth[i]) / std::abs(double(b.depth[i])));
  }
  return d;
}

}  // namespace facelab::test
