// The visibility buffer (DESIGN.md §5): per pixel of a region of interest, the front-most triangle id,
// perspective-correct barycentrics and camera-space depth; the rasteriser kernel and its C++ twin.
#pragma once

#include <cstdint>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"

namespace facelab {

// Pixels [x0, x1) × [y0, y1) of the plate (integer pixel indices; pixel i covers [i, i+1)).
struct PixelRegion {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  long pixel_count() const { return long(width()) * height(); }
};

// Host copy; pixel (x, y) of the plate is entry (y − y0)·width + (x − x0).
struct VisibilityBuffer {
  PixelRegion region;
  std::vector<std::int32_t> triangle;  // triangle id, −1 where no triangle covers the pixel centre
  std::vector<float> barycentrics;     // 2 per pixel: (b1, b2) of the triangle's 2nd and 3rd vertex;
                                       // b0 = 1 − b1 − b2; perspective-correct
  std::vector<float> depth;            // camera-space z at the pixel centre; 0 where empty
};

// The region of interest around a set of points (e.g. the face region's projected vertices): their
// bounding box on the plate grown by `margin` pixels, clipped to [0, width) × [0, height). Points that are
// not finite are ignored; none left gives an empty region.
PixelRegion bounding_region(const std::vector<float>& pixels, const std::vector<int>& vertices, int width,
                            int height, int margin = 1);

// How raster_cover min-combines depth keys: 64-bit atom_min (cl_khr_int64_extended_atomics), or an
// atom_cmpxchg loop (cl_khr_int64_base_atomics only). Both give the same buffer; the default takes atom_min
// where the device has it. The choice is for benchmarks and drivers whose atom_min is slow.
enum class DepthTest { kDeviceDefault, kAtomicMin, kCompareExchange };

// Rasterises triangles given by id into a visibility buffer: coverage by pixel centre (top-left rule, edge
// functions in 64-bit integers on vertices snapped to 1/256 px), depth order (z, triangle id) so equal depths
// resolve to the lower id. Both sides of a triangle are drawn; triangles with a vertex at camera z <= 1e-3
// (rig units) or projecting beyond 2^21 px are dropped whole; the camera's distortion is ignored (the
// raster is undistorted, DESIGN.md §4). kernels/shared/raster.h says why.
class Rasteriser {
 public:
  // Error(kDevice) when the device lacks the atomics `depth_test` needs.
  explicit Rasteriser(compute::Context& context, DepthTest depth_test = DepthTest::kDeviceDefault);

  // camera_positions: vertex_count × 3 floats on the device; triangles: all the mesh's triangles
  // (triangle_count × 3 ids) on the device; triangle_ids: which of them to draw (ids stay global). Ids and
  // vertex indices beyond the buffers' sizes are skipped. A region outside the plate (camera width ×
  // height, when set) is Error(kUsage).
  void rasterise(const cl::Buffer& camera_positions, const cl::Buffer& triangles,
                 const cl::Buffer& triangle_ids, int triangle_id_count, const Intrinsics& camera,
                 const PixelRegion& region);

  // Device buffers of the last call, laid out as VisibilityBuffer.
  const cl::Buffer& triangle_buffer() const { return triangle_; }
  const cl::Buffer& barycentric_buffer() const { return barycentrics_; }
  const cl::Buffer& depth_buffer() const { return depth_; }
  const PixelRegion& region() const { return region_; }
  VisibilityBuffer read() const;
  double last_kernel_ms() const { return last_kernel_ms_; }  // all raster kernels of the last call

 private:
  void reserve(long pixels);

  compute::Context& context_;
  PixelRegion region_;
  long capacity_ = 0;  // pixels the buffers hold
  cl::Buffer keys_;    // (bits(z) << 32 | id) per pixel, the depth test's state
  cl::Buffer setups_;  // per triangle id: its setup, from the cover pass for the resolve pass
  std::size_t setup_capacity_ = 0;  // bytes
  cl::Buffer triangle_, barycentrics_, depth_;
  cl::Kernel cover_, resolve_;
  double last_kernel_ms_ = 0;
};

// The twin: every triangle against every pixel centre of its bounding box, with kernels/shared/raster.h's
// arithmetic. An id or vertex index out of range is Error(kUsage).
VisibilityBuffer rasterise_twin(const std::vector<float>& camera_positions,
                                const std::vector<std::int32_t>& triangles,
                                const std::vector<std::int32_t>& triangle_ids, const Intrinsics& camera,
                                const PixelRegion& region);

// How many of the listed triangles cover each pixel centre of the region, depth ignored (the twin's
// coverage test alone): what the tests use to check a mesh for cracks and double cover.
std::vector<int> coverage_counts_twin(const std::vector<float>& camera_positions,
                                      const std::vector<std::int32_t>& triangles,
                                      const std::vector<std::int32_t>& triangle_ids, const Intrinsics& camera,
                                      const PixelRegion& region);

}  // namespace facelab
