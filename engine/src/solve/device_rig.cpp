#include "facelab/device_rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "facelab/error.h"

namespace facelab {

std::vector<float> vertex_major_deltas(const Rig& rig, int identity_modes) {
  const int shapes = identity_modes + rig.expression_count();
  std::vector<float> deltas(std::max<std::size_t>(3 * std::size_t(shapes) * rig.vertex_count, 1), 0.0f);
  for (int s = 0; s < shapes; ++s) {
    const float* source = stacked_shape(rig, identity_modes, s);
    for (int v = 0; v < rig.vertex_count; ++v)
      for (int c = 0; c < 3; ++c) deltas[(std::size_t(v) * shapes + s) * 3 + c] = source[3 * std::size_t(v) + c];
  }
  return deltas;
}

DeviceRig::DeviceRig(compute::Context& context, const Rig& rig, int identity_modes, const std::string& sample_region)
    : context_(context),
      rig_(rig),
      evaluator_(context, rig, identity_modes),
      adjacency_(build_vertex_triangles(rig.triangles, rig.vertex_count, opaque_triangles(rig))),
      normals_(context, rig.triangles, rig.vertex_count, adjacency_),
      rasteriser_(context),
      opaque_(opaque_triangles(rig)),
      sampleable_(rig.triangle_count(), 0) {
  const RigRegion& region = rig.region(sample_region);
  if (region.last_face < region.first_face)
    throw Error(ErrorKind::kValidation, "sample region '" + sample_region + "' has no faces").file(rig.source.string());
  std::vector<std::uint8_t> opaque(rig.triangle_count(), 0);
  for (std::int32_t t : opaque_) opaque[t] = 1;
  std::vector<std::uint8_t> used(rig.vertex_count, 0);
  for (int t = rig.first_triangle[region.first_face]; t < rig.first_triangle[region.last_face + 1]; ++t) {
    if (!opaque[t]) continue;
    sampleable_[t] = 1;
    for (int k = 0; k < 3; ++k) used[rig.triangles[3 * t + k]] = 1;
  }
  for (int v = 0; v < rig.vertex_count; ++v)
    if (used[v]) sample_vertices_.push_back(v);
  normal_derivatives_ = std::make_unique<NormalDerivativesKernel>(context, rig.triangles, rig.vertex_count, adjacency_);
  triangles_ = compute::upload(context, rig.triangles, "the rig's triangles");
  opaque_ids_ = compute::upload(context, opaque_, "the opaque triangle ids");
  shape_count_ = identity_modes + rig.expression_count();
  deltas_ = compute::upload(context, vertex_major_deltas(rig, identity_modes), "the rig's vertex-major deltas");
  set_albedo(std::vector<float>(3 * std::size_t(rig.vertex_count), 0.5f));
}

DeviceRig::~DeviceRig() = default;

void DeviceRig::set_albedo(const std::vector<float>& albedo) {
  if (albedo.size() != 3 * std::size_t(rig_.vertex_count))
    throw Error(ErrorKind::kUsage, "the albedo holds " + std::to_string(albedo.size()) + " values; the rig's " +
                                       std::to_string(rig_.vertex_count) + " vertices need 3 each")
        .file(rig_.source.string());
  albedo_ = albedo;
  albedo_buffer_ = compute::upload(context_, albedo_, "the albedo");
}

void DeviceRig::evaluate(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera) {
  const auto start = std::chrono::steady_clock::now();
  evaluator_.evaluate(coefficients, pose, camera);
  normals_.compute(evaluator_.camera_positions());
  pixels_.clear();
  render_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

PixelRegion DeviceRig::sample_window(const Intrinsics& camera, int margin) const {
  if (pixels_.empty()) {
    pixels_.resize(2 * std::size_t(rig_.vertex_count));
    compute::check(context_.queue().enqueueReadBuffer(evaluator_.pixels(), CL_TRUE, 0, sizeof(float) * pixels_.size(),
                                                      pixels_.data()),
                   "reading the projected vertices");
  }
  return bounding_region(pixels_, sample_vertices_, camera.width, camera.height, margin);
}

namespace {

void check_occluder_size(const Intrinsics& camera, const std::vector<float>* occluder_depth) {
  if (occluder_depth && occluder_depth->size() != std::size_t(camera.width) * camera.height)
    throw Error(ErrorKind::kUsage, "the occluder depth is not " + std::to_string(camera.width) + "×" +
                                       std::to_string(camera.height));
}

// Whether something else (occluder_depth, camera-sized) is nearer than this rig's `depth` at plate pixel (x, y).
bool occluded(const Intrinsics& camera, const std::vector<float>* occluder_depth, int x, int y, float depth) {
  return occluder_depth && (*occluder_depth)[std::size_t(y) * camera.width + x] < depth;
}

// The plate pixels (x0 + i·stride, y0 + j·stride) as the pixels (i, j) of a camera: the same pinhole scaled by
// 1/stride about the grid's first pixel centre, so that its pixel centres are the grid's.
Intrinsics grid_camera(const Intrinsics& camera, int x0, int y0, int stride, int columns, int rows) {
  Intrinsics grid = camera;
  grid.fx = camera.fx / stride;
  grid.fy = camera.fy / stride;
  grid.cx = (camera.cx - x0 - 0.5) / stride + 0.5;
  grid.cy = (camera.cy - y0 - 0.5) / stride + 0.5;
  grid.width = columns;
  grid.height = rows;
  return grid;
}

// The first pixel at or after `from` on the grid of `stride`: the grid is anchored to the plate's pixels, not to
// the region, so that a region that moves by a pixel between two linearisations keeps sampling the same pixels
// and their costs stay comparable.
int first_on_grid(int from, int stride) { return (from + stride - 1) / stride * stride; }

}  // namespace

DeviceRig::Grid DeviceRig::rasterise_grid(const Intrinsics& camera, const PixelRegion& region, int stride) {
  Grid grid;
  grid.stride = stride;
  grid.x0 = first_on_grid(region.x0, stride);
  grid.y0 = first_on_grid(region.y0, stride);
  grid.columns = std::max(0, (region.x1 - grid.x0 + stride - 1) / stride);
  grid.rows = std::max(0, (region.y1 - grid.y0 + stride - 1) / stride);
  if (grid.columns == 0 || grid.rows == 0) return grid;
  const Intrinsics at = stride == 1 ? camera : grid_camera(camera, grid.x0, grid.y0, stride, grid.columns, grid.rows);
  const PixelRegion covered = stride == 1 ? region : PixelRegion{0, 0, grid.columns, grid.rows};
  rasteriser_.rasterise(evaluator_.camera_positions(), triangles_, opaque_ids_, static_cast<int>(opaque_.size()),
                        at, covered);
  grid.visibility = rasteriser_.read();
  return grid;
}

std::vector<std::uint8_t> DeviceRig::coverage(const Intrinsics& camera, const PixelRegion& region,
                                               const std::vector<float>* occluder_depth) {
  check_occluder_size(camera, occluder_depth);
  std::vector<std::uint8_t> covered(std::size_t(std::max(0L, region.pixel_count())), 0);
  if (covered.empty()) return covered;
  const Grid grid = rasterise_grid(camera, region, 1);
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) {
      const std::size_t i = std::size_t(y - region.y0) * region.width() + (x - region.x0);
      const std::int32_t t = grid.visibility.triangle[i];
      covered[i] = t >= 0 && sampleable_[t] && !occluded(camera, occluder_depth, x, y, grid.visibility.depth[i]);
    }
  return covered;
}

SurfaceSamples DeviceRig::draw_samples(const Intrinsics& camera, int max_samples,
                                       const std::vector<float>* occluder_depth) {
  SurfaceSamples samples;
  const PixelRegion region = sample_window(camera, 1);
  if (region.pixel_count() <= 0) return samples;
  check_occluder_size(camera, occluder_depth);
  // The sample grid's stride takes at most max_samples of the covered pixels. Where the region holds many
  // times that, the covered pixels are counted on a probe grid of at least 4·max_samples points, and only the
  // sample grid is rasterised (a 1080p face: a ninth and a 36th of the pixels), not every pixel.
  const int probe = std::max(1, static_cast<int>(std::sqrt(double(region.pixel_count()) / max_samples) / 2));
  Grid grid = rasterise_grid(camera, region, probe);
  long covered = 0;
  for (std::int32_t t : grid.visibility.triangle) covered += t >= 0 && sampleable_[t];
  const double estimate = double(covered) * probe * probe;
  const int stride = estimate <= max_samples ? 1 : static_cast<int>(std::ceil(std::sqrt(estimate / max_samples)));
  if (stride % probe != 0) grid = rasterise_grid(camera, region, stride);
  // The grid is walked in blocks of kBlock × kBlock points, so that consecutive samples (a chunk of the
  // linearisation's work-group) lie on one patch of the face and share its vertices' rows in cache.
  constexpr int kBlock = 4;
  const int x0 = first_on_grid(region.x0, stride), y0 = first_on_grid(region.y0, stride), step = kBlock * stride;
  for (int by = y0; by < region.y1; by += step)
    for (int bx = x0; bx < region.x1; bx += step)
      for (int y = by; y < std::min(by + step, region.y1); y += stride)
        for (int x = bx; x < std::min(bx + step, region.x1); x += stride) {
          const long i = long((y - grid.y0) / grid.stride) * grid.columns + (x - grid.x0) / grid.stride;
          const std::int32_t t = grid.visibility.triangle[i];
          if (t < 0 || !sampleable_[t]) continue;
          if (occluded(camera, occluder_depth, x, y, grid.visibility.depth[i])) continue;
          samples.triangles.push_back(t);
          samples.barycentrics.push_back(grid.visibility.barycentrics[2 * i]);
          samples.barycentrics.push_back(grid.visibility.barycentrics[2 * i + 1]);
        }
  // The linearisation differentiates the normals of these samples' vertices only.
  normal_derivatives_->set_vertices(samples.vertices(rig_.triangles, rig_.vertex_count));
  return samples;
}

void DeviceRig::set_key_visibility(SurfaceSamples& samples, const std::array<float, 3>& direction) {
  samples.key_visibility.clear();
  if (samples.count() == 0) return;
  if (!key_occluders_)
    key_occluders_ = std::make_unique<VertexVisibility>(rig_.triangles, rig_.vertex_count, opaque_);
  const std::vector<float> positions = evaluator_.read().camera_positions;
  key_occluders_->update(positions);
  samples.key_visibility =
      key_occluders_->key_visibility(positions, rig_.triangles, samples.triangles, samples.barycentrics, direction);
}

DeviceFrameInputs DeviceRig::inputs(const Pose& pose, const Intrinsics& camera, const ShLight& light) const {
  DeviceFrameInputs in;
  in.camera_positions = &evaluator_.camera_positions();
  in.normals = &normals_.normals();
  in.albedo = &albedo_buffer_;
  in.triangles = &triangles_;
  in.pose = pose;
  in.camera = camera;
  in.light = light;
  in.specular = specular_;
  return in;
}

DeviceFrameInputs DeviceRig::linearization_inputs(const Pose& pose, const Intrinsics& camera, const ShLight& light,
                                                  const ColumnTable& table) {
  normal_derivatives_->compute(evaluator_.camera_positions(), normals_, deltas_, shape_count_, table, pose);
  DeviceFrameInputs in = inputs(pose, camera, light);
  in.normal_derivatives = &normal_derivatives_->derivatives();
  in.vertex_count = rig_.vertex_count;
  return in;
}

std::vector<float> DeviceRig::host_normal_derivatives(const HostCopies& host, const ColumnTable& table,
                                                      const Pose& pose) const {
  return normal_derivatives_twin(host.camera_positions, rig_.triangles, adjacency_, normal_derivatives_->vertices(),
                                 host_deltas(), shape_count_, table, pose);
}

DeviceRig::HostCopies DeviceRig::read() const {
  HostCopies out;
  const RigEvaluation evaluation = evaluator_.read();
  out.camera_positions = evaluation.camera_positions;
  out.pixels = evaluation.pixels;
  out.normals = normals_.read();
  return out;
}

const std::vector<float>& DeviceRig::host_deltas() const {
  if (host_deltas_.empty()) host_deltas_ = vertex_major_deltas(rig_, evaluator_.identity_modes());
  return host_deltas_;
}

}  // namespace facelab
