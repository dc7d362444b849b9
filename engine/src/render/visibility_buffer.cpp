#include "facelab/visibility_buffer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "facelab/error.h"
#include "shared/raster.h"

namespace facelab {
namespace {

// Work-group sizes, with the global sizes padded to them: left to itself, PoCL takes a divisor of the
// global size, often tiny for a region's pixel count, and pays its per-group overhead for every few items.
constexpr std::size_t kCoverGroup = 64;
constexpr std::size_t kResolveGroup = 256;

std::size_t padded(std::size_t items, std::size_t group) { return (items + group - 1) / group * group; }

struct FloatCamera {
  float intrinsics[4];  // fx, fy, cx, cy
};

FloatCamera float_camera(const Intrinsics& camera) {
  return {{static_cast<float>(camera.fx), static_cast<float>(camera.fy), static_cast<float>(camera.cx),
           static_cast<float>(camera.cy)}};
}

void check_region(const PixelRegion& region, const Intrinsics& camera) {
  const bool inverted = region.x1 < region.x0 || region.y1 < region.y0;
  const bool outside = region.x0 < 0 || region.y0 < 0 || (camera.width > 0 && region.x1 > camera.width) ||
                       (camera.height > 0 && region.y1 > camera.height);
  if (inverted || outside)
    throw Error(ErrorKind::kUsage, "region [" + std::to_string(region.x0) + ", " + std::to_string(region.y0) +
                                       ", " + std::to_string(region.x1) + ", " + std::to_string(region.y1) +
                                       ") is not a region of the " + std::to_string(camera.width) + "×" +
                                       std::to_string(camera.height) + " plate");
}

// Host-side triangle setup as raster.cl's raster_load does it, with range errors instead of skips.
class TwinMesh {
 public:
  TwinMesh(const std::vector<float>& positions, const std::vector<std::int32_t>& triangles,
           const Intrinsics& camera, const PixelRegion& region)
      : positions_(positions), triangles_(triangles), camera_(float_camera(camera)),
        bounds_{region.x0, region.y0, region.x1, region.y1} {}

  bool setup(std::int32_t id, RasterTriangle* t) const {
    const long triangle_count = static_cast<long>(triangles_.size() / 3);
    if (id < 0 || id >= triangle_count)
      throw Error(ErrorKind::kUsage, "triangle id " + std::to_string(id) + " is not one of the mesh's " +
                                         std::to_string(triangle_count));
    const float* p[3];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = triangles_[3 * static_cast<std::size_t>(id) + k];
      if (v < 0 || static_cast<std::size_t>(v) >= positions_.size() / 3)
        throw Error(ErrorKind::kUsage, "triangle " + std::to_string(id) + " names vertex " + std::to_string(v) +
                                           ", beyond the " + std::to_string(positions_.size() / 3) +
                                           " positions");
      p[k] = &positions_[3 * static_cast<std::size_t>(v)];
    }
    return raster_setup(p[0], p[1], p[2], camera_.intrinsics, bounds_, t) != 0;
  }

 private:
  const std::vector<float>& positions_;
  const std::vector<std::int32_t>& triangles_;
  FloatCamera camera_;
  int bounds_[4];
};

}  // namespace

PixelRegion bounding_region(const std::vector<float>& pixels, const std::vector<int>& vertices, int width,
                            int height, int margin) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (int v : vertices) {
    const double u = pixels.at(2 * static_cast<std::size_t>(v)), w = pixels.at(2 * static_cast<std::size_t>(v) + 1);
    if (!std::isfinite(u) || !std::isfinite(w)) continue;
    x0 = std::min(x0, u);
    y0 = std::min(y0, w);
    x1 = std::max(x1, u);
    y1 = std::max(y1, w);
  }
  if (!(x0 <= x1)) return {};
  auto clip = [](double value, int limit) { return static_cast<int>(std::clamp(value, 0.0, double(limit))); };
  PixelRegion region{clip(std::floor(x0) - margin, width), clip(std::floor(y0) - margin, height),
                     clip(std::ceil(x1) + margin, width), clip(std::ceil(y1) + margin, height)};
  if (region.x1 <= region.x0 || region.y1 <= region.y0) return {};
  return region;
}

Rasteriser::Rasteriser(compute::Context& context, DepthTest depth_test) : context_(context) {
  const compute::DeviceInfo& device = context_.device();
  if (depth_test == DepthTest::kDeviceDefault)
    depth_test = device.int64_extended_atomics ? DepthTest::kAtomicMin : DepthTest::kCompareExchange;
  const bool atomic_min = depth_test == DepthTest::kAtomicMin;
  if (!device.int64_base_atomics || (atomic_min && !device.int64_extended_atomics))
    throw Error(ErrorKind::kDevice, device.name + " lacks " +
                                        (atomic_min ? "cl_khr_int64_extended_atomics" : "cl_khr_int64_base_atomics") +
                                        ", which the rasteriser's depth test needs")
        .kernel("raster.cl");
  const std::string options = atomic_min ? "" : "-DRASTER_CAS_MIN";
  cover_ = context_.kernel("raster.cl", "raster_cover", options);
  resolve_ = context_.kernel("raster.cl", "raster_resolve", options);
}

void Rasteriser::reserve(long pixels) {
  if (pixels <= capacity_) return;
  cl_int status = CL_SUCCESS;
  const cl::Context& cl_context = context_.context();
  keys_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_ulong) * pixels, nullptr, &status);
  compute::check(status, "allocating the depth keys", "raster_cover");
  triangle_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_int) * pixels, nullptr, &status);
  compute::check(status, "allocating the triangle ids", "raster_resolve");
  barycentrics_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, 2 * sizeof(cl_float) * pixels, nullptr, &status);
  compute::check(status, "allocating the barycentrics", "raster_resolve");
  depth_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_float) * pixels, nullptr, &status);
  compute::check(status, "allocating the depths", "raster_resolve");
  capacity_ = pixels;
}

void Rasteriser::rasterise(const cl::Buffer& camera_positions, const cl::Buffer& triangles,
                           const cl::Buffer& triangle_ids, int triangle_id_count, const Intrinsics& camera,
                           const PixelRegion& region) {
  check_region(region, camera);
  region_ = region;
  last_kernel_ms_ = 0;
  const long pixels = region.pixel_count();
  if (pixels == 0) return;
  reserve(pixels);

  const FloatCamera f = float_camera(camera);
  const cl_float4 camera_arg = {{f.intrinsics[0], f.intrinsics[1], f.intrinsics[2], f.intrinsics[3]}};
  const cl_int4 region_arg = {{region.x0, region.y0, region.x1, region.y1}};
  const int vertex_capacity = static_cast<int>(camera_positions.getInfo<CL_MEM_SIZE>() / (3 * sizeof(float)));
  const int triangle_capacity = static_cast<int>(triangles.getInfo<CL_MEM_SIZE>() / (3 * sizeof(cl_int)));

  const std::size_t setup_bytes = sizeof(RasterTriangle) * std::max(triangle_capacity, 1);
  if (setup_bytes > setup_capacity_) {
    cl_int status = CL_SUCCESS;
    setups_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, setup_bytes, nullptr, &status);
    compute::check(status, "allocating the triangle setups", "raster_cover");
    setup_capacity_ = setup_bytes;
  }

  const cl::CommandQueue& queue = context_.queue();
  cl::Event clear, cover, resolve;
  const cl_ulong empty = RASTER_EMPTY_KEY;
  compute::check(queue.enqueueFillBuffer(keys_, empty, 0, sizeof(cl_ulong) * pixels, nullptr, &clear),
                 "clearing the depth keys", "raster_cover");

  if (triangle_id_count > 0) {
    int arg = 0;
    cover_.setArg(arg++, camera_positions);
    cover_.setArg(arg++, vertex_capacity);
    cover_.setArg(arg++, triangles);
    cover_.setArg(arg++, triangle_capacity);
    cover_.setArg(arg++, triangle_ids);
    cover_.setArg(arg++, triangle_id_count);
    cover_.setArg(arg++, camera_arg);
    cover_.setArg(arg++, region_arg);
    cover_.setArg(arg++, keys_);
    cover_.setArg(arg++, setups_);
    const std::size_t group = std::min(kCoverGroup, context_.device().max_work_group_size);
    compute::check(queue.enqueueNDRangeKernel(cover_, cl::NullRange, cl::NDRange(padded(triangle_id_count, group)),
                                              cl::NDRange(group), nullptr, &cover),
                   "enqueueing the triangle coverage", "raster_cover");
  }

  int arg = 0;
  resolve_.setArg(arg++, setups_);
  resolve_.setArg(arg++, region_arg);
  resolve_.setArg(arg++, keys_);
  resolve_.setArg(arg++, triangle_);
  resolve_.setArg(arg++, barycentrics_);
  resolve_.setArg(arg++, depth_);
  const std::size_t group = std::min(kResolveGroup, context_.device().max_work_group_size);
  compute::check(queue.enqueueNDRangeKernel(resolve_, cl::NullRange, cl::NDRange(padded(pixels, group)),
                                            cl::NDRange(group), nullptr, &resolve),
                 "enqueueing the visibility resolve", "raster_resolve");
  compute::check(resolve.wait(), "running the rasteriser", "raster_resolve");
  last_kernel_ms_ = compute::elapsed_ms(clear) + compute::elapsed_ms(resolve) +
                    (triangle_id_count > 0 ? compute::elapsed_ms(cover) : 0.0);
}

VisibilityBuffer Rasteriser::read() const {
  VisibilityBuffer out;
  out.region = region_;
  const std::size_t n = region_.pixel_count();
  out.triangle.resize(n);
  out.barycentrics.resize(2 * n);
  out.depth.resize(n);
  if (n == 0) return out;
  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueReadBuffer(triangle_, CL_TRUE, 0, n * sizeof(cl_int), out.triangle.data()),
                 "reading the triangle ids", "raster_resolve");
  compute::check(queue.enqueueReadBuffer(barycentrics_, CL_TRUE, 0, 2 * n * sizeof(float),
                                         out.barycentrics.data()),
                 "reading the barycentrics", "raster_resolve");
  compute::check(queue.enqueueReadBuffer(depth_, CL_TRUE, 0, n * sizeof(float), out.depth.data()),
                 "reading the depths", "raster_resolve");
  return out;
}

VisibilityBuffer rasterise_twin(const std::vector<float>& camera_positions,
                                const std::vector<std::int32_t>& triangles,
                                const std::vector<std::int32_t>& triangle_ids, const Intrinsics& camera,
                                const PixelRegion& region) {
  check_region(region, camera);
  const TwinMesh mesh(camera_positions, triangles, camera, region);
  const int width = region.width();
  std::vector<raster_u64> keys(region.pixel_count(), RASTER_EMPTY_KEY);
  for (std::int32_t id : triangle_ids) {
    RasterTriangle t;
    if (!mesh.setup(id, &t)) continue;
    for (int j = t.y_first; j <= t.y_last; ++j)
      for (int i = t.x_first; i <= t.x_last; ++i) {
        raster_i64 e[3];
        raster_edges_at(&t, i, j, e);
        if (!raster_inside(&t, e)) continue;
        raster_u64& key = keys[static_cast<std::size_t>(j - region.y0) * width + (i - region.x0)];
        key = std::min(key, raster_depth_key(raster_depth(&t, e), id));
      }
  }

  VisibilityBuffer out;
  out.region = region;
  out.triangle.assign(keys.size(), -1);
  out.barycentrics.assign(2 * keys.size(), 0.0f);
  out.depth.assign(keys.size(), 0.0f);
  for (std::size_t at = 0; at < keys.size(); ++at) {
    if (keys[at] == RASTER_EMPTY_KEY) continue;
    const auto id = static_cast<std::int32_t>(keys[at] & 0xFFFFFFFFu);
    RasterTriangle t;
    mesh.setup(id, &t);
    raster_i64 e[3];
    raster_edges_at(&t, region.x0 + static_cast<int>(at % width), region.y0 + static_cast<int>(at / width), e);
    out.triangle[at] = id;
    out.depth[at] = raster_depth(&t, e);
    raster_barycentrics(&t, e, out.depth[at], &out.barycentrics[2 * at]);
  }
  return out;
}

std::vector<int> coverage_counts_twin(const std::vector<float>& camera_positions,
                                      const std::vector<std::int32_t>& triangles,
                                      const std::vector<std::int32_t>& triangle_ids, const Intrinsics& camera,
                                      const PixelRegion& region) {
  check_region(region, camera);
  const TwinMesh mesh(camera_positions, triangles, camera, region);
  std::vector<int> counts(region.pixel_count(), 0);
  for (std::int32_t id : triangle_ids) {
    RasterTriangle t;
    if (!mesh.setup(id, &t)) continue;
    for (int j = t.y_first; j <= t.y_last; ++j)
      for (int i = t.x_first; i <= t.x_last; ++i) {
        raster_i64 e[3];
        raster_edges_at(&t, i, j, e);
        if (raster_inside(&t, e)) ++counts[static_cast<std::size_t>(j - region.y0) * region.width() + (i - region.x0)];
      }
  }
  return counts;
}

}  // namespace facelab
