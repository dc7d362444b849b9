#include "facelab/device_rig.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "facelab/error.h"
#include "facelab/vertex_visibility.h"

namespace facelab {

std::vector<float> vertex_major_deltas(const Rig& rig, int identity_modes) {
  const int shapes = identity_modes + rig.expression_count();
  const std::size_t values = 3 * std::size_t(rig.vertex_count);
  std::vector<float> deltas(std::max<std::size_t>(3 * std::size_t(shapes) * rig.vertex_count, 1), 0.0f);
  for (int s = 0; s < shapes; ++s) {
    const float* source = s < identity_modes ? rig.identity_deltas.data() + s * values
                                             : rig.expression_deltas.data() + (s - identity_modes) * values;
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

SurfaceSamples DeviceRig::draw_samples(const Intrinsics& camera, int max_samples,
                                       const std::vector<float>* occluder_depth) {
  SurfaceSamples samples;
  const PixelRegion region = sample_window(camera, 1);
  if (region.pixel_count() <= 0) return samples;
  rasteriser_.rasterise(evaluator_.camera_positions(), triangles_, opaque_ids_, static_cast<int>(opaque_.size()),
                        camera, region);
  visibility_ = rasteriser_.read();
  if (occluder_depth && occluder_depth->size() != std::size_t(camera.width) * camera.height)
    throw Error(ErrorKind::kUsage, "the occluder depth is not " + std::to_string(camera.width) + "×" +
                                       std::to_string(camera.height));
  long covered = 0;
  for (std::int32_t t : visibility_.triangle) covered += t >= 0 && sampleable_[t];
  const int stride = covered <= max_samples ? 1 : static_cast<int>(std::ceil(std::sqrt(double(covered) / max_samples)));
  // The grid is anchored to the plate's pixels, not to the region: a region that moves by a pixel between two
  // linearisations keeps sampling the same pixels, so their costs stay comparable.
  const auto first_on_grid = [stride](int from) { return (from + stride - 1) / stride * stride; };
  // The grid is walked in blocks of kBlock × kBlock points, so that consecutive samples (a chunk of the
  // linearisation's work-group) lie on one patch of the face and share its vertices' rows in cache.
  constexpr int kBlock = 4;
  const int x0 = first_on_grid(region.x0), y0 = first_on_grid(region.y0), step = kBlock * stride;
  for (int by = y0; by < region.y1; by += step)
    for (int bx = x0; bx < region.x1; bx += step)
      for (int y = by; y < std::min(by + step, region.y1); y += stride)
        for (int x = bx; x < std::min(bx + step, region.x1); x += stride) {
          const long i = long(y - region.y0) * region.width() + (x - region.x0);
          const std::int32_t t = visibility_.triangle[i];
          if (t < 0 || !sampleable_[t]) continue;
          if (occluder_depth && (*occluder_depth)[std::size_t(y) * camera.width + x] < visibility_.depth[i]) continue;
          samples.triangles.push_back(t);
          samples.barycentrics.push_back(visibility_.barycentrics[2 * i]);
          samples.barycentrics.push_back(visibility_.barycentrics[2 * i + 1]);
        }
  // The linearisation differentiates the normals of these samples' vertices only.
  normal_derivatives_->set_vertices(samples.vertices(rig_.triangles, rig_.vertex_count));
  return samples;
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
