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
constexpr std::size_t kVertexGroup = 256;
constexpr std::size_t kCoverGroup = 64;
constexpr std::size_t kResolveGroup = 256;
constexpr std::size_t kTileGroup = 8;
constexpr int kTile = 16;  // raster.cl's RASTER_TILE

std::size_t padded(std::size_t items, std::size_t group) { return (items + group - 1) / group * group; }

// Enqueues `kernel` over `items` work-items in groups of `group` (or the device's largest, when smaller).
void enqueue(compute::Context& context, const cl::Kernel& kernel, std::size_t items, std::size_t group,
             cl::Event* event, const char* what, const char* kernel_name) {
  group = std::min(group, context.device().max_work_group_size);
  compute::check(context.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(padded(items, group)),
                                                      cl::NDRange(group), nullptr, event),
                 what, kernel_name);
}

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
    RasterVertex projected[3];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = triangles_[3 * static_cast<std::size_t>(id) + k];
      if (v < 0 || static_cast<std::size_t>(v) >= positions_.size() / 3)
        throw Error(ErrorKind::kUsage, "triangle " + std::to_string(id) + " names vertex " + std::to_string(v) +
                                           ", beyond the " + std::to_string(positions_.size() / 3) +
                                           " positions");
      raster_project(&positions_[3 * static_cast<std::size_t>(v)], camera_.intrinsics, &projected[k]);
    }
    return raster_setup(&projected[0], &projected[1], &projected[2], bounds_, t) != 0;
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

Rasteriser::Rasteriser(compute::Context& context, DepthTest depth_test)
    : context_(context), depth_test_(depth_test) {
  const compute::DeviceInfo& device = context_.device();
  if (depth_test_ == DepthTest::kDeviceDefault) depth_test_ = DepthTest::kTileBinning;
  const bool atomic_min = depth_test_ == DepthTest::kAtomicMin;
  const bool compare_exchange = depth_test_ == DepthTest::kCompareExchange;
  if ((atomic_min || compare_exchange) &&
      (!device.int64_base_atomics || (atomic_min && !device.int64_extended_atomics)))
    throw Error(ErrorKind::kDevice, device.name + " lacks " +
                                        (atomic_min ? "cl_khr_int64_extended_atomics" : "cl_khr_int64_base_atomics") +
                                        ", which the rasteriser's atomic depth test needs")
        .kernel("raster.cl");
  // The atomics pragmas of raster.cl need the extensions named even when the binning path runs.
  const std::string options =
      (!device.int64_extended_atomics || compare_exchange) ? "-DRASTER_CAS_MIN" : "";
  project_ = context_.kernel("raster.cl", "raster_project_vertices", options);
  if (depth_test_ == DepthTest::kTileBinning) {
    bin_count_ = context_.kernel("raster.cl", "raster_bin_count", options);
    bin_offsets_ = context_.kernel("raster.cl", "raster_bin_offsets", options);
    bin_fill_ = context_.kernel("raster.cl", "raster_bin_fill", options);
    tile_ = context_.kernel("raster.cl", "raster_tile", options);
  } else {
    cover_ = context_.kernel("raster.cl", "raster_cover", options);
    resolve_ = context_.kernel("raster.cl", "raster_resolve", options);
  }
}

const cl::Buffer& Rasteriser::ensure(Storage& storage, std::size_t bytes, const char* what) {
  bytes = std::max<std::size_t>(bytes, 16);
  if (bytes > storage.bytes) {
    cl_int status = CL_SUCCESS;
    storage.buffer = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, bytes, nullptr, &status);
    compute::check(status, std::string("allocating ") + what, "raster.cl");
    storage.bytes = bytes;
  }
  return storage.buffer;
}

void Rasteriser::reserve(long pixels) {
  if (pixels <= capacity_) return;
  cl_int status = CL_SUCCESS;
  const cl::Context& cl_context = context_.context();
  if (depth_test_ != DepthTest::kTileBinning) {
    keys_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_ulong) * pixels, nullptr, &status);
    compute::check(status, "allocating the depth keys", "raster_cover");
  }
  triangle_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_int) * pixels, nullptr, &status);
  compute::check(status, "allocating the triangle ids", "raster.cl");
  barycentrics_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, 2 * sizeof(cl_float) * pixels, nullptr, &status);
  compute::check(status, "allocating the barycentrics", "raster.cl");
  depth_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, sizeof(cl_float) * pixels, nullptr, &status);
  compute::check(status, "allocating the depths", "raster.cl");
  capacity_ = pixels;
}

void Rasteriser::rasterise(const cl::Buffer& camera_positions, const cl::Buffer& triangles,
                           const cl::Buffer& triangle_ids, int triangle_id_count, const Intrinsics& camera,
                           const PixelRegion& region) {
  check_region(region, camera);
  region_ = region;
  last_times_ = {};
  const long pixels = region.pixel_count();
  if (pixels == 0) return;
  reserve(pixels);

  const FloatCamera f = float_camera(camera);
  const cl_float4 camera_arg = {{f.intrinsics[0], f.intrinsics[1], f.intrinsics[2], f.intrinsics[3]}};
  const cl_int4 region_arg = {{region.x0, region.y0, region.x1, region.y1}};
  const int vertex_capacity = static_cast<int>(camera_positions.getInfo<CL_MEM_SIZE>() / (3 * sizeof(float)));
  const int triangle_capacity = static_cast<int>(triangles.getInfo<CL_MEM_SIZE>() / (3 * sizeof(cl_int)));
  ensure(setups_, sizeof(RasterTriangle) * std::max(triangle_capacity, 1), "the triangle setups");

  cl::Event project;
  int arg = 0;
  project_.setArg(arg++, camera_positions);
  project_.setArg(arg++, vertex_capacity);
  project_.setArg(arg++, camera_arg);
  project_.setArg(arg++, ensure(vertices_, sizeof(RasterVertex) * std::max(vertex_capacity, 1), "the vertices"));
  if (vertex_capacity > 0)
    enqueue(context_, project_, vertex_capacity, kVertexGroup, &project, "enqueueing the vertex projection",
            "raster_project_vertices");
  if (depth_test_ == DepthTest::kTileBinning)
    bin_and_cover(triangles, triangle_ids, triangle_id_count, triangle_capacity, vertex_capacity, region_arg);
  else
    cover_and_resolve(triangles, triangle_ids, triangle_id_count, triangle_capacity, vertex_capacity, region_arg);
  if (vertex_capacity > 0) last_times_.project_ms = compute::elapsed_ms(project);
}

void Rasteriser::bin_and_cover(const cl::Buffer& triangles, const cl::Buffer& triangle_ids, int triangle_id_count,
                               int triangle_capacity, int vertex_capacity, const cl_int4& region_arg) {
  const cl::CommandQueue& queue = context_.queue();
  const cl_int2 tiles = {{(region_.width() + kTile - 1) / kTile, (region_.height() + kTile - 1) / kTile}};
  const int tile_count = tiles.s[0] * tiles.s[1];
  const cl::Buffer& counts = ensure(tile_counts_, sizeof(cl_int) * tile_count, "the tile counts");
  const cl::Buffer& offsets = ensure(tile_offsets_, sizeof(cl_int) * (tile_count + 1), "the tile offsets");
  const cl::Buffer& cursors = ensure(tile_cursors_, sizeof(cl_int) * tile_count, "the tile cursors");
  const cl::Buffer& ranges =
      ensure(tile_ranges_, sizeof(cl_int4) * std::max(triangle_id_count, 1), "the tile ranges");

  cl::Event clear, count, sum, fill, cover;
  const cl_int zero = 0;
  compute::check(queue.enqueueFillBuffer(counts, zero, 0, sizeof(cl_int) * tile_count, nullptr, &clear),
                 "clearing the tile counts", "raster_bin_count");
  if (triangle_id_count > 0) {
    int arg = 0;
    bin_count_.setArg(arg++, vertices_.buffer);
    bin_count_.setArg(arg++, vertex_capacity);
    bin_count_.setArg(arg++, triangles);
    bin_count_.setArg(arg++, triangle_capacity);
    bin_count_.setArg(arg++, triangle_ids);
    bin_count_.setArg(arg++, triangle_id_count);
    bin_count_.setArg(arg++, region_arg);
    bin_count_.setArg(arg++, tiles);
    bin_count_.setArg(arg++, setups_.buffer);
    bin_count_.setArg(arg++, ranges);
    bin_count_.setArg(arg++, counts);
    enqueue(context_, bin_count_, triangle_id_count, kCoverGroup, &count, "enqueueing the tile counts",
            "raster_bin_count");
  }
  int arg = 0;
  bin_offsets_.setArg(arg++, counts);
  bin_offsets_.setArg(arg++, tile_count);
  bin_offsets_.setArg(arg++, offsets);
  bin_offsets_.setArg(arg++, cursors);
  enqueue(context_, bin_offsets_, 1, 1, &sum, "enqueueing the tile offsets", "raster_bin_offsets");
  cl_int listed = 0;
  cl::Event listed_read;
  compute::check(queue.enqueueReadBuffer(offsets, CL_FALSE, sizeof(cl_int) * tile_count, sizeof(cl_int), &listed,
                                         nullptr, &listed_read),
                 "reading the tile list length", "raster_bin_offsets");
  // The lists keep their size from frame to frame, so the length is checked after the fact and a frame
  // that outgrows them is covered again rather than every frame waiting for it.
  ensure(tile_triangles_, 2 * sizeof(cl_int) * std::max(triangle_id_count, 1), "the tile lists");
  for (;;) {
    const int capacity = static_cast<int>(tile_triangles_.bytes / sizeof(cl_int));
    if (triangle_id_count > 0) {
      arg = 0;
      bin_fill_.setArg(arg++, triangle_ids);
      bin_fill_.setArg(arg++, triangle_id_count);
      bin_fill_.setArg(arg++, tiles);
      bin_fill_.setArg(arg++, ranges);
      bin_fill_.setArg(arg++, cursors);
      bin_fill_.setArg(arg++, tile_triangles_.buffer);
      bin_fill_.setArg(arg++, capacity);
      enqueue(context_, bin_fill_, triangle_id_count, kCoverGroup, &fill, "enqueueing the tile lists",
              "raster_bin_fill");
    }
    arg = 0;
    tile_.setArg(arg++, setups_.buffer);
    tile_.setArg(arg++, offsets);
    tile_.setArg(arg++, tile_triangles_.buffer);
    tile_.setArg(arg++, capacity);
    tile_.setArg(arg++, region_arg);
    tile_.setArg(arg++, tiles);
    tile_.setArg(arg++, triangle_);
    tile_.setArg(arg++, barycentrics_);
    tile_.setArg(arg++, depth_);
    enqueue(context_, tile_, tile_count, kTileGroup, &cover, "enqueueing the tiles", "raster_tile");
    compute::check(cover.wait(), "running the rasteriser", "raster_tile");
    compute::check(listed_read.wait(), "reading the tile list length", "raster_bin_offsets");
    if (listed <= capacity) break;
    ensure(tile_triangles_, sizeof(cl_int) * listed, "the tile lists");
    compute::check(queue.enqueueCopyBuffer(offsets, cursors, 0, 0, sizeof(cl_int) * tile_count),
                   "resetting the tile cursors", "raster_bin_fill");
  }
  last_times_.bin_ms = compute::elapsed_ms(clear) + compute::elapsed_ms(sum) +
                       (triangle_id_count > 0 ? compute::elapsed_ms(count) + compute::elapsed_ms(fill) : 0.0);
  last_times_.cover_ms = compute::elapsed_ms(cover);
}

void Rasteriser::cover_and_resolve(const cl::Buffer& triangles, const cl::Buffer& triangle_ids,
                                   int triangle_id_count, int triangle_capacity, int vertex_capacity,
                                   const cl_int4& region_arg) {
  const cl::CommandQueue& queue = context_.queue();
  const long pixels = region_.pixel_count();
  cl::Event clear, cover, resolve;
  const cl_ulong empty = RASTER_EMPTY_KEY;
  compute::check(queue.enqueueFillBuffer(keys_, empty, 0, sizeof(cl_ulong) * pixels, nullptr, &clear),
                 "clearing the depth keys", "raster_cover");
  if (triangle_id_count > 0) {
    int arg = 0;
    cover_.setArg(arg++, vertices_.buffer);
    cover_.setArg(arg++, vertex_capacity);
    cover_.setArg(arg++, triangles);
    cover_.setArg(arg++, triangle_capacity);
    cover_.setArg(arg++, triangle_ids);
    cover_.setArg(arg++, triangle_id_count);
    cover_.setArg(arg++, region_arg);
    cover_.setArg(arg++, keys_);
    cover_.setArg(arg++, setups_.buffer);
    enqueue(context_, cover_, triangle_id_count, kCoverGroup, &cover, "enqueueing the triangle coverage",
            "raster_cover");
  }
  int arg = 0;
  resolve_.setArg(arg++, setups_.buffer);
  resolve_.setArg(arg++, region_arg);
  resolve_.setArg(arg++, keys_);
  resolve_.setArg(arg++, triangle_);
  resolve_.setArg(arg++, barycentrics_);
  resolve_.setArg(arg++, depth_);
  enqueue(context_, resolve_, pixels, kResolveGroup, &resolve, "enqueueing the visibility resolve", "raster_resolve");
  compute::check(resolve.wait(), "running the rasteriser", "raster_resolve");
  last_times_.clear_ms = compute::elapsed_ms(clear);
  last_times_.cover_ms = triangle_id_count > 0 ? compute::elapsed_ms(cover) : 0.0;
  last_times_.resolve_ms = compute::elapsed_ms(resolve);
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
