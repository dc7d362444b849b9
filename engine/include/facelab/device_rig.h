// One actor's rig on the device for the solve: evaluation at the current parameters with camera-space normals,
// the visibility buffer that surface samples are drawn from (DESIGN.md §5 "Samples"), the albedo, and the
// inputs of the linearisation kernel (linearize.h); host copies of the same for the twin.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "facelab/compute.h"
#include "facelab/key_light.h"
#include "facelab/linearize.h"
#include "facelab/normal_derivatives.h"
#include "facelab/normals.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/vertex_visibility.h"
#include "facelab/visibility_buffer.h"

namespace facelab {

// The linearisation's layout of the rig's shapes (shared/linearize.h's fl_shape_delta): per vertex the deltas of the
// first `identity_modes` identity modes, then of the expressions, 3 floats each; RigEvaluator's order, transposed.
std::vector<float> vertex_major_deltas(const Rig& rig, int identity_modes);

class DeviceRig {
 public:
  // Samples are drawn on the triangles of `sample_region` ("face") that opaque_triangles(rig) keeps; every opaque
  // triangle is rasterised, so the eyes and teeth hide the samples they cover.
  DeviceRig(compute::Context& context, const Rig& rig, int identity_modes, const std::string& sample_region = "face");
  ~DeviceRig();

  void set_albedo(const std::vector<float>& albedo);  // 3 per vertex, linear RGB
  const std::vector<float>& albedo() const { return albedo_; }
  // The actor's specular scale (docs/design.md §5: 1 skin's, 0 Lambertian), given to every term's samples.
  void set_specular(float specular) { specular_ = specular; }
  float specular() const { return specular_; }

  // Evaluates the rig and its camera-space normals at (coefficients, pose) for `camera`.
  void evaluate(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera);

  // Rasterises the last evaluation and takes up to `max_samples` of the sample region's covered pixels on a
  // regular grid (every k-th pixel in x and y). `occluder_depth`, when given, is camera-sized (width × height):
  // the camera-space depth of whatever else is in front (another actor; 0 for a matte's holdout, +inf where
  // nothing is), and a pixel where it is nearer than this rig gives no sample.
  SurfaceSamples draw_samples(const Intrinsics& camera, int max_samples,
                              const std::vector<float>* occluder_depth = nullptr);
  // Which pixels of `region` (plate pixels of `camera`, row-major) the last evaluation's sample region shows:
  // 1 where one of its triangles is the nearest at the pixel's centre and `occluder_depth` (as draw_samples
  // takes it) puts nothing nearer. Every pixel is rasterised.
  std::vector<std::uint8_t> coverage(const Intrinsics& camera, const PixelRegion& region,
                                     const std::vector<float>* occluder_depth = nullptr);
  // Fills samples.key_visibility at the last evaluation: each sample's visibility toward a key light in the unit
  // camera-space `direction` (VertexVisibility::key_visibility on the opaque triangles, refit to this evaluation),
  // 0 in its cast shadows. Whatever the key's radiance: a key that starts at 0 needs its shadows to grow.
  void set_key_visibility(SurfaceSamples& samples, const std::array<float, 3>& direction);
  // The region of the plate the last evaluation's sample region covers, grown by `margin` pixels.
  PixelRegion sample_window(const Intrinsics& camera, int margin) const;

  DeviceFrameInputs inputs(const Pose& pose, const Intrinsics& camera, const ShLight& light) const;
  // The same with the normal derivatives along `table` at the last evaluation (`pose` must be its pose), for
  // DeviceTermKernel::linearize; computed on each call.
  DeviceFrameInputs linearization_inputs(const Pose& pose, const Intrinsics& camera, const ShLight& light,
                                         const ColumnTable& table);

  // Host copies of the last evaluation, for the twin: camera positions, camera-space normals.
  struct HostCopies {
    std::vector<float> camera_positions, normals, pixels;
  };
  HostCopies read() const;
  // Host copies for the twin: normal_derivatives_twin over the same vertices.
  std::vector<float> host_normal_derivatives(const HostCopies& host, const ColumnTable& table, const Pose& pose) const;

  const Rig& rig() const { return rig_; }
  int identity_modes() const { return evaluator_.identity_modes(); }
  const cl::Buffer& triangle_buffer() const { return triangles_; }
  double last_render_ms() const { return render_ms_; }

 private:
  // A visibility buffer on the plate pixels (x0 + i·stride, y0 + j·stride), entry (i, j) at j·columns + i.
  struct Grid {
    int stride = 1, x0 = 0, y0 = 0, columns = 0, rows = 0;
    VisibilityBuffer visibility;
  };
  // Rasterises the last evaluation at the grid of `stride` over `region` (plate pixels).
  Grid rasterise_grid(const Intrinsics& camera, const PixelRegion& region, int stride);

  compute::Context& context_;
  const Rig& rig_;
  RigEvaluator evaluator_;
  VertexTriangles adjacency_;  // the normals' rows (opaque triangles)
  NormalsKernel normals_;
  std::unique_ptr<NormalDerivativesKernel> normal_derivatives_;
  std::unique_ptr<VertexVisibility> key_occluders_;  // made on the first key
  Rasteriser rasteriser_;
  std::vector<std::int32_t> opaque_;
  std::vector<std::uint8_t> sampleable_;  // per triangle id
  std::vector<int> sample_vertices_;      // vertices of the sample region's triangles, for windows
  cl::Buffer triangles_, opaque_ids_, albedo_buffer_, deltas_;
  int shape_count_ = 0;
  std::vector<float> albedo_;
  float specular_ = 1.0f;
  const std::vector<float>& host_deltas() const;  // vertex_major_deltas(), as on the device, made on first use
  mutable std::vector<float> host_deltas_;
  mutable std::vector<float> pixels_;
  double render_ms_ = 0;
};

}  // namespace facelab
