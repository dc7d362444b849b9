// Rig evaluation (DESIGN.md §5 geometry): vertices = neutral + identity deltas · α + expression deltas · w,
// then camera space and projection, for all vertices or a subset, on the device; and its C++ twin.
#pragma once

#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/rig.h"

namespace facelab {

struct RigCoefficients {
  std::vector<float> expressions;  // one per rig expression (missing trailing entries are 0)
  std::vector<float> identity;     // α; shorter than the evaluator's modes means the rest are 0
};

// Host copies of one evaluation; n = vertex count or subset size, in subset order.
struct RigEvaluation {
  std::vector<float> rig_positions;     // n × 3, rig space
  std::vector<float> camera_positions;  // n × 3, camera space
  std::vector<float> pixels;            // n × 2, continuous pixel coordinates (distorted when the
                                        // intrinsics have distortion)
};

// How rig_evaluate spreads the vertices over work-items (kernels/rig.cl); 0 means the device's default.
// For tuning and benchmarks: every shape gives the same numbers.
struct RigKernelShape {
  int vertices_per_item = 0;  // 4, 8, 16, 32 or 64 consecutive vertices per work-item
  int work_group_size = 0;    // 0: the OpenCL runtime chooses
};

// Holds the rig's neutral and deltas (the first `identity_modes` identity modes) on the device.
// Errors: identity_modes beyond the rig's, too many coefficients, or a subset index that is not a vertex
// are Error(kUsage). Vertices at z <= 0 in camera space get meaningless (possibly infinite) pixels: the
// projection does not test depth, the visibility and sampling stages do.
class RigEvaluator {
 public:
  RigEvaluator(compute::Context& context, const Rig& rig, int identity_modes, RigKernelShape shape = {});

  // Runs the kernel and waits for it; `subset` empty means every vertex (indices may repeat). Results stay
  // on the device until read().
  void evaluate(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera,
                const std::vector<int>& subset = {});
  RigEvaluation read() const;

  // Device buffers of the last evaluation (float, layouts as RigEvaluation, possibly longer than
  // evaluated_count()), for the kernels after it.
  const cl::Buffer& rig_positions() const { return rig_positions_; }
  const cl::Buffer& camera_positions() const { return camera_positions_; }
  const cl::Buffer& pixels() const { return pixels_; }
  int evaluated_count() const { return evaluated_count_; }
  int identity_modes() const { return identity_modes_; }
  double last_kernel_ms() const { return last_kernel_ms_; }  // from the event's profiling info
  const RigKernelShape& shape() const { return shape_; }     // with the defaults filled in

 private:
  void reserve_outputs(int count);
  // Runs the kernel from `base` (the neutral, or base_) over the listed shapes.
  void run(const cl::Buffer& base, const std::vector<int>& shapes, const std::vector<float>& values,
           const Pose& pose, const Intrinsics& camera, const std::vector<int>& subset);

  compute::Context& context_;
  int vertex_count_ = 0, expression_count_ = 0, identity_modes_ = 0;
  int shape_stride_ = 0;     // floats per shape on the device (vertices padded to 64)
  int output_capacity_ = 0;  // vertices the output buffers hold
  int subset_capacity_ = 0;
  RigKernelShape shape_;
  cl::Buffer neutral_, deltas_, coefficients_, shapes_, subset_;
  cl::Buffer base_;                   // the neutral plus the identity part at base_identity_
  std::vector<float> base_identity_;
  bool base_ready_ = false;
  cl::Buffer rig_positions_, camera_positions_, pixels_;
  cl::Kernel kernel_, subset_kernel_;
  int evaluated_count_ = 0;
  double last_kernel_ms_ = 0;
};

// Shape s of the evaluator's order (the first `identity_modes` identity modes, then the expressions): its
// 3·vertex_count deltas in the rig.
const float* stacked_shape(const Rig& rig, int identity_modes, int s);

// The twin: plain single-threaded C++ with the kernel's float arithmetic in the same order.
RigEvaluation evaluate_rig_twin(const Rig& rig, int identity_modes, const RigCoefficients& coefficients,
                                const Pose& pose, const Intrinsics& camera,
                                const std::vector<int>& subset = {});

}  // namespace facelab
