// The image model of the photometric term (DESIGN.md §5): linear RGB c = a ⊙ Σ_k L_k Y_k(n), a the
// interpolated per-vertex albedo, n the normalised interpolated camera-space normal, L 9 × RGB SH light.
// The basis is defined once in kernels/shared/sh.h for kernels, twins and the solver's derivatives.
#pragma once

#include <array>
#include <vector>

#include "facelab/compute.h"
#include "facelab/visibility_buffer.h"

namespace facelab {

// Row k (k = l² + l + m) holds (R, G, B); irradiance/π is folded in (a constant environment of radiance R
// is L₀ = R / 0.282095, all other rows 0).
using ShLight = std::array<std::array<float, 3>, 9>;
ShLight constant_light(float r, float g, float b);

// The shaded region: RGB per pixel of the visibility buffer's region (0 where empty) and a coverage mask.
struct ShadedImage {
  PixelRegion region;
  std::vector<float> rgb;    // 3 per pixel
  std::vector<float> mask;   // 1 where a triangle covers the pixel, else 0
};

class Shader {
 public:
  explicit Shader(compute::Context& context);
  // normals and albedo: vertex_count × 3 floats on the device; triangles as given to the rasteriser.
  void shade(const Rasteriser& visibility, const cl::Buffer& triangles, const cl::Buffer& normals,
             const cl::Buffer& albedo, const ShLight& light);
  const cl::Buffer& rgb_buffer() const { return rgb_; }
  ShadedImage read() const;
  double last_kernel_ms() const { return last_kernel_ms_; }

 private:
  compute::Context& context_;
  PixelRegion region_;
  cl::Buffer rgb_, light_;
  cl::Kernel kernel_;
  double last_kernel_ms_ = 0;
};

ShadedImage shade_twin(const VisibilityBuffer& visibility, const std::vector<std::int32_t>& triangles,
                       const std::vector<float>& normals, const std::vector<float>& albedo,
                       const ShLight& light);

}  // namespace facelab
