// The image model of the photometric term (DESIGN.md §5, docs/design.md §5): linear RGB
// c = a ⊙ (Σ_k L_k Y_k(n) + V · K · max(0, n·d)) + s · F(n·v) · Σ_k L_k Ŷ_k(r), a the interpolated per-vertex
// albedo, n the normalised interpolated camera-space normal, L 9 × RGB SH light, a key light (facelab/key_light.h:
// direction d, radiance K) seen with the pixel's visibility V toward it (0 in its cast shadow), and a white
// specular lobe: the SH light's radiance along the mirrored view r, weighted by skin's Fresnel F and the actor's
// scale s (1 skin's, 0 Lambertian). The model is written once in kernels/shared/shading.h for kernels, twins and
// the solver's derivatives.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "facelab/compute.h"
#include "facelab/key_light.h"
#include "facelab/visibility_buffer.h"

namespace facelab {

// Row k (k = l² + l + m) holds (R, G, B); irradiance/π is folded in (a constant environment of radiance R
// is L₀ = R / 0.282095, all other rows 0). Contiguous: the 27 floats the kernels take.
using ShLight = std::array<std::array<float, 3>, 9>;
ShLight constant_light(float r, float g, float b);
// The light for radiance SH coefficients ℓ (the environment's own projection onto the basis): the cosine
// lobe folded in, L_k = (Â_l / π) ℓ_k with Â = (π, 2π/3, π/4) for bands l = 0, 1, 2.
ShLight irradiance_from_radiance(const ShLight& radiance);

// The shaded region: RGB per pixel of the visibility buffer's region (0 where empty) and a coverage mask.
struct ShadedImage {
  PixelRegion region;
  std::vector<float> rgb;   // 3 per pixel
  std::vector<float> mask;  // 1 where a triangle covers the pixel, else 0
};

class Shader {
 public:
  explicit Shader(compute::Context& context);

  // Shades the region of a visibility buffer held on the device (layouts as VisibilityBuffer:
  // pixel_triangles one int per pixel, −1 where empty; pixel_barycentrics (b1, b2) per pixel), e.g. a
  // Rasteriser's triangle_buffer() and barycentric_buffer(). triangles: 3 vertex ids per triangle id, as
  // given to the rasteriser; positions and normals (camera space) and albedo: 3 floats per vertex; specular: the
  // actor's scale of the specular lobe. key: the key light; key_visibility: one float per pixel of the region, the
  // pixel's visibility toward the key (1 lit, 0 in its cast shadow), which only a ray cast can say and the kernel
  // cannot, so it comes from the host (e.g. VertexVisibility::key_visibility, as RigRenderer does). It may be null
  // while the key is off (the pixels are then lit, which changes nothing); with the key on it is needed (else
  // Error(kUsage)), so that a forgotten shadow is not silently lit. Waits for the kernel.
  void shade(const PixelRegion& region, const cl::Buffer& pixel_triangles, const cl::Buffer& pixel_barycentrics,
             const cl::Buffer& triangles, const cl::Buffer& positions, const cl::Buffer& normals,
             const cl::Buffer& albedo, const ShLight& light, const KeyLight& key,
             const cl::Buffer* key_visibility, float specular);

  // Device buffers of the last call: rgb 3 floats per pixel, mask 1 float per pixel (possibly longer than
  // the region).
  const cl::Buffer& rgb_buffer() const { return rgb_; }
  const cl::Buffer& mask_buffer() const { return mask_; }
  const PixelRegion& region() const { return region_; }
  ShadedImage read() const;
  double last_kernel_ms() const { return last_kernel_ms_; }

 private:
  compute::Context& context_;
  PixelRegion region_;
  long capacity_ = 0;  // pixels the rgb and mask buffers hold
  cl::Buffer rgb_, mask_, light_, key_;
  cl::Kernel kernel_;
  double last_kernel_ms_ = 0;
};

// The twin: the kernel's arithmetic (shared/shading.h) on host copies. key_visibility: one float per pixel of the
// visibility buffer's region, as the kernel's; empty means lit everywhere, allowed only while the key is off (else
// Error(kUsage), as the kernel's null buffer); another length is Error(kValidation).
ShadedImage shade_twin(const VisibilityBuffer& visibility, const std::vector<std::int32_t>& triangles,
                       const std::vector<float>& positions, const std::vector<float>& normals,
                       const std::vector<float>& albedo, const ShLight& light, const KeyLight& key,
                       const std::vector<float>& key_visibility, float specular);

}  // namespace facelab
