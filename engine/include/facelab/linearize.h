// Linearisation of a device loss term on one frame (DESIGN.md §6): per surface sample the residuals and Jacobian
// rows over the frame's active columns, reduced on the device into JᵀWJ and JᵀWr (kernels/linearize.cl), the
// cost at frozen samples, the albedo gradient gathered per vertex, and the C++ twin of all three.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/key_light.h"
#include "facelab/loss_term.h"
#include "facelab/plates.h"
#include "facelab/shading.h"

namespace facelab {

// Which blocks one frame's rows span, in the kernel's column order: pose (6: r, t), weights (one per
// expression), light (27), key light (5), identity (the evaluator's modes). Inactive blocks have no columns.
struct FrameColumns {
  // key: the key light's radiance (3) and direction steps (2), after the light's; specular: the actor's scale of
  // the specular lobe, one column after the identity's.
  bool pose = true, weights = false, light = false, key = false, identity = false, specular = false;
  int expression_count = 0, identity_modes = 0;
  int count() const;
  int weights_offset() const;   // −1 when inactive
  int light_offset() const;
  int key_offset() const;
  int identity_offset() const;
  int specular_offset() const;
};
constexpr int kKeyColumns = 5;  // kernels/shared/linearize.h FL_KEY_COLUMNS

// The weights block's parameters: w_j itself, except mouthClose, whose parameter is s ∈ [0, 1] with
// mouthClose = s · jawOpen (ICT: alone it pushes the lower lip through the upper).
struct WeightCoupling {
  int mouth_close = -1, jaw_open = -1;  // expression indices; −1: the rig has no such pair
  static WeightCoupling of(const std::vector<std::string>& expressions);
  std::vector<double> weights(const std::vector<double>& parameters) const;
  std::vector<double> parameters(const std::vector<double>& weights) const;
};

// Per column: kind, index, and for weights/identity columns ∂X/∂θ as at most two rig shapes with coefficients
// (shapes numbered as on the device: identity modes first, then expressions).
struct ColumnTable {
  std::vector<std::int32_t> columns;   // 4 per column: kind, index, shape a, shape b (kernels/shared/linearize.h)
  std::vector<float> coefficients;     // 2 per column
  static ColumnTable build(const FrameColumns& layout, const WeightCoupling& coupling,
                           const std::vector<double>& weight_parameters);
  int count() const { return static_cast<int>(columns.size() / 4); }
  // Per block of FL_COLUMN_BLOCK columns (shared/linearize.h), 1 where it holds a geometric column: the kernels
  // skip the others' motions, normal derivatives and geometric row fill (a tracked frame's light block).
  std::vector<std::int32_t> geometric_blocks() const;
};

// Surface samples frozen for one linearisation: a triangle id and the visibility buffer's (b1, b2) each, and
// their visibility toward the key light (VertexVisibility::key_visibility; empty: every sample sees it).
struct SurfaceSamples {
  std::vector<std::int32_t> triangles;
  std::vector<float> barycentrics;
  std::vector<float> key_visibility;
  int count() const { return static_cast<int>(triangles.size()); }
  // The vertices of the samples' triangles (of `triangles`, the rig's), in increasing id.
  std::vector<int> vertices(const std::vector<std::int32_t>& triangles, int vertex_count) const;
};

// The plate's pixels that samples may read: a window of the (pyramid level's) plate, held as the coefficients of
// its interpolating cubic B-spline (kernels/shared/linearize.h samples it), so that the interpolant passes
// through every pixel's value at its centre.
struct PlateWindow {
  int x0 = 0, y0 = 0;
  Image pixels;  // B-spline coefficients, linear RGB; NaN where the plate is (a NaN pixel spoils only its support)
};

// The window `region` of `plate` (clipped to it), prefiltered into B-spline coefficients (mirror boundaries).
PlateWindow make_plate_window(const Image& plate, const PixelRegion& region);

// The window `region` (clipped to `coarse`) of pyramid level `level` ≥ 1 as the face sees it: `coarse` is that
// level, whose pixels are box averages of 2^level × 2^level full-size pixels of `plate`. Where `covered` marks
// some of a pixel's full-size pixels but not all (the face's silhouette, a lid over the eyeball), the pixel is
// the average of the marked ones instead: the model is point-sampled, and the box would blend the face with
// what lies beyond its edge (the background), which pulls the face inward, away from the camera. `covered`:
// one flag per full-size pixel of `covered_region`, row-major. The pixels, not yet prefiltered.
Image face_level_window(const Image& coarse, const Image& plate, int level, const PixelRegion& region,
                        const std::vector<std::uint8_t>& covered, const PixelRegion& covered_region);

// JᵀWJ (full symmetric, columns × columns, row-major), JᵀWr and the cost λΣρ(r) of one term on one frame.
struct NormalEquations {
  int columns = 0;
  std::vector<double> hessian, gradient;
  double cost = 0;
  long residuals = 0;
  explicit NormalEquations(int column_count = 0);
  void add(const NormalEquations& other);  // same columns
};

// The frame constants of kernels/shared/linearize.h: [R | t], J_l(r), fx fy cx cy k1 k2, the actor's specular
// scale, the key light and its direction's tangents (key_tangents), rounded to float once.
constexpr int kFrameConstants = 40;
std::array<float, kFrameConstants> frame_constants(const Pose& pose, const Intrinsics& camera, float specular,
                                                   const KeyLight& key);

// One frame's inputs on the device: the rig's evaluation at the current parameters (camera-space positions
// and normals) and what the samples read.
struct DeviceFrameInputs {
  const cl::Buffer* camera_positions = nullptr;  // 3 floats per vertex
  const cl::Buffer* normals = nullptr;           // camera space
  const cl::Buffer* albedo = nullptr;            // 3 floats per vertex
  const cl::Buffer* triangles = nullptr;         // the rig's triangles
  // For linearize(): NormalDerivativesKernel::derivatives() at this evaluation along the same column table, and
  // the rig's vertex count (its layout).
  const cl::Buffer* normal_derivatives = nullptr;
  int vertex_count = 0;
  Pose pose;
  Intrinsics camera;                             // of the pyramid level
  ShLight light{};
  KeyLight key;                                  // off: no key light
  float specular = 1.0f;                         // the actor's specular scale (Shot's ActorSpec::specular)
};

// Host copies of the same, for the twin.
struct TwinFrameInputs {
  const std::vector<float>* camera_positions = nullptr;
  const std::vector<float>* normals = nullptr;
  const std::vector<float>* albedo = nullptr;
  const std::vector<std::int32_t>* triangles = nullptr;
  const std::vector<float>* normal_derivatives = nullptr;  // normal_derivatives_twin, for linearize_twin
  int vertex_count = 0;
  Pose pose;
  Intrinsics camera;
  ShLight light{};
  KeyLight key;
  float specular = 1.0f;
};

// Per vertex: the albedo gradient of the term, Σ λw r ∂r/∂a (3), and a diagonal majorizer of its Gauss-Newton
// matrix (3): the row sums, Σ_s w_v λw (∂r/∂a)², so that a −= g/h is a descent step (kernels/linearize.cl).
using AlbedoGradient = std::vector<float>;  // 6 per vertex

// How many consecutive columns a work-item of the linearisation's kernels takes at once (kernels/shared/lanes.h):
// 8 on a CPU, one float8 of its vector unit; 1 on a GPU, whose consecutive work-items take consecutive columns.
int column_lanes(const compute::DeviceInfo& device);

// The block of [J | r]ᵀ[J | r] that one work-item of the linearisation accumulates: `rows` consecutive rows by
// `width` consecutive columns (1, 4 or 8; the row fill goes in runs of the same width). 0 takes the device's: 8
// rows by column_lanes() (on a GPU, consecutive work-items then read consecutive local memory banks).
struct ReductionTile {
  int rows = 0;
  int width = 0;
};

// What the linearisation kernel runs: all of it (the solve), or for bench/solve's split of its time into
// "residual + Jacobian" and "reduction" one part alone: the samples and their rows without the sums, or the
// sums over rows of constants without samples or rows. A part alone gives meaningless normal equations.
enum class KernelParts { kAll, kSamplesAndRows, kReduction };

// A device loss term's kernels on one device, built per column count (kernels/linearize.cl). Samples and the
// plate window are uploaded once per linearisation round and stay frozen while the parameters move.
class DeviceTermKernel {
 public:
  // Error(kKernel) naming the term's library when its source does not compile. `tile`: the block of JᵀWJ a
  // work-item sums (kernels/linearize.cl; the result is the same bits for any); its zeros take the device's.
  DeviceTermKernel(compute::Context& context, const LossTerm& term, ReductionTile tile = {},
                   KernelParts parts = KernelParts::kAll);

  // `triangles` and `vertex_count`: the rig's, for the albedo gather lists (vertex → samples).
  void set_samples(const SurfaceSamples& samples, const std::vector<std::int32_t>& triangles, int vertex_count);
  void set_plate(const PlateWindow& plate);

  // The term's λ at pyramid `level` (LossTerm::weight) is multiplied by `scale` on the device (the solve
  // normalises the photometric term per residual count, so that its weight means the same at every pyramid level
  // and resolution).
  void set_weight_scale(double scale, int level = 0) {
    weight_scale_ = scale;
    level_ = level;
  }

  NormalEquations linearize(const DeviceFrameInputs& frame, const ColumnTable& columns);
  NormalEquations cost(const DeviceFrameInputs& frame);  // cost and residual count only
  // From the last linearize(): per vertex of the rig (vertex_count), gathered over the samples.
  AlbedoGradient albedo_gradient(int vertex_count);

  int samples_per_group() const { return samples_per_group_; }
  int samples_per_chunk() const;  // a work-group's samples per pass of its rows through the reduction
  int group_size() const { return group_size_; }
  ReductionTile tile() const { return tile_; }
  double last_kernel_ms() const { return last_kernel_ms_; }

 private:
  cl::Kernel& linearize_kernel(int columns);

  compute::Context& context_;
  const LossTerm& term_;
  std::string source_;
  std::vector<float> params_;
  int group_size_ = 64;
  int samples_per_group_ = 256;
  ReductionTile tile_;
  KernelParts parts_ = KernelParts::kAll;
  std::map<int, cl::Kernel> linearize_kernels_;
  std::map<int, std::vector<std::int32_t>> entry_tables_, tile_tables_;
  cl::Kernel cost_kernel_, gather_kernel_;
  cl::Buffer sample_triangles_, sample_barycentrics_, sample_key_visibility_, sample_albedo_, plate_, params_buffer_, frame_buffer_,
      light_buffer_, column_table_, geometric_blocks_, tile_table_, partial_hessian_, partial_gradient_,
      partial_cost_, gather_offsets_, gather_entries_, vertex_albedo_;
  std::size_t sample_triangles_bytes_ = 0, sample_barycentrics_bytes_ = 0, sample_key_visibility_bytes_ = 0,
              sample_albedo_bytes_ = 0,
              plate_bytes_ = 0, column_table_bytes_ = 0, geometric_blocks_bytes_ = 0, tile_table_bytes_ = 0,
              partial_hessian_bytes_ = 0, partial_gradient_bytes_ = 0, partial_cost_bytes_ = 0,
              gather_offsets_bytes_ = 0, gather_entries_bytes_ = 0, vertex_albedo_bytes_ = 0;
  SurfaceSamples samples_;
  std::array<int, 4> window_{};
  int vertex_count_ = 0;
  double weight_scale_ = 1.0;
  int level_ = 0;
  double last_kernel_ms_ = 0;
};

// The twin: the same residuals, rows and sums per sample in plain C++ (double accumulation), through the
// plugin's host-compiled per-sample function.
NormalEquations linearize_twin(const LossTerm& term, const SurfaceSamples& samples, const PlateWindow& plate,
                               const TwinFrameInputs& frame, const ColumnTable& columns,
                               AlbedoGradient* albedo_gradient = nullptr, int vertex_count = 0);

// The residuals alone (unweighted, 3 per sample slot, NaN where a sample is not usable), for gradient checks.
std::vector<float> residuals_twin(const LossTerm& term, const SurfaceSamples& samples, const PlateWindow& plate,
                                  const TwinFrameInputs& frame);

}  // namespace facelab
