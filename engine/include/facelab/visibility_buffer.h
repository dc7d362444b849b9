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

// How the depth test combines keys (bits(z) << 32 | triangle id): per tile in a private tile of keys after
// binning the triangles (int32 atomics only; the default, fastest on PoCL: bench/render), or per pixel of
// the region with 64-bit atom_min (cl_khr_int64_extended_atomics) or an atom_cmpxchg loop
// (cl_khr_int64_base_atomics). All give the same buffer; the choice is for benchmarks and for devices where
// another is faster. kernels/raster.cl says why binning is the default.
enum class DepthTest { kDeviceDefault, kTileBinning, kAtomicMin, kCompareExchange };

// Device time of one rasterise() call per pass, from the OpenCL profiling events. Tile binning: project,
// bin (count, offsets, fill, and the read of the list length between them is not device time), cover
// (raster_tile, which resolves too). Atomic depth tests: project, clear, cover, resolve.
struct RasterTimes {
  double project_ms = 0, clear_ms = 0, bin_ms = 0, cover_ms = 0, resolve_ms = 0;
  double total_ms() const { return project_ms + clear_ms + bin_ms + cover_ms + resolve_ms; }
};

// Rasterises triangles given by id into a visibility buffer: coverage by pixel centre (top-left rule, edge
// functions in 64-bit integers on vertices snapped to 1/256 px), depth order (z, triangle id) so equal depths
// resolve to the lower id. Both sides of a triangle are drawn; triangles with a vertex at camera z <= 1e-3
// (rig units) or projecting beyond 2^21 px are dropped whole; the camera's distortion is ignored (the
// raster is undistorted, DESIGN.md §4). kernels/shared/raster.h says why.
class Rasteriser {
 public:
  // Error(kDevice) when the device lacks the 64-bit atomics an atomic `depth_test` needs.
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
  double last_kernel_ms() const { return last_times_.total_ms(); }  // all raster kernels of the last call
  const RasterTimes& last_times() const { return last_times_; }

 private:
  void reserve(long pixels);
  // The passes after the vertex projection, for the two kinds of depth test.
  void bin_and_cover(const cl::Buffer& triangles, const cl::Buffer& triangle_ids, int triangle_id_count,
                     int triangle_capacity, int vertex_capacity, const cl_int4& region_arg);
  void cover_and_resolve(const cl::Buffer& triangles, const cl::Buffer& triangle_ids, int triangle_id_count,
                         int triangle_capacity, int vertex_capacity, const cl_int4& region_arg);

  // A device buffer that only grows, so that frames of one size allocate once.
  struct Storage {
    cl::Buffer buffer;
    std::size_t bytes = 0;
  };
  const cl::Buffer& ensure(Storage& storage, std::size_t bytes, const char* what);

  compute::Context& context_;
  DepthTest depth_test_;
  PixelRegion region_;
  long capacity_ = 0;  // pixels the output buffers hold
  Storage vertices_;  // RasterVertex per vertex
  Storage setups_;    // RasterTriangle per triangle id, from binning or cover for the last pass
  // Tile binning: per listed triangle its tile range; per tile its count, list offset and fill cursor;
  // the lists.
  Storage tile_ranges_, tile_counts_, tile_offsets_, tile_cursors_, tile_triangles_;
  cl::Buffer keys_;    // atomic depth tests: (bits(z) << 32 | id) per pixel
  cl::Buffer triangle_, barycentrics_, depth_;
  cl::Kernel project_, bin_count_, bin_offsets_, bin_fill_, tile_, cover_, resolve_;
  RasterTimes last_times_;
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
