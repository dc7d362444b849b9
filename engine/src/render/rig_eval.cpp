#include "facelab/rig_eval.h"

#include <algorithm>
#include <string>

#include "facelab/error.h"
#include "shared/projection.h"

namespace facelab {
namespace {

// rig.cl reads whole blocks of up to 64 vertices, so the device copies pad the vertex count to 64.
constexpr int kVertexPadding = 64;

int padded(int vertex_count) { return (vertex_count + kVertexPadding - 1) / kVertexPadding * kVertexPadding; }

void check_rig(const Rig& rig, int identity_modes) {
  const std::size_t values = static_cast<std::size_t>(rig.vertex_count) * 3;
  if (rig.neutral.size() != values ||
      rig.expression_deltas.size() != values * rig.expression_count() ||
      rig.identity_deltas.size() != values * rig.identity_count())
    throw Error(ErrorKind::kValidation, "rig arrays do not match its vertex, expression and identity counts")
        .file(rig.source.string());
  if (identity_modes < 0 || identity_modes > rig.identity_count())
    throw Error(ErrorKind::kUsage, "cannot evaluate " + std::to_string(identity_modes) +
                                       " identity modes: the rig has " + std::to_string(rig.identity_count()))
        .file(rig.source.string());
}

// The coefficients in the kernel's shape order (identity modes, then expressions), zero-filled.
std::vector<float> stacked_coefficients(int identity_modes, int expression_count,
                                        const RigCoefficients& coefficients) {
  if (coefficients.identity.size() > static_cast<std::size_t>(identity_modes))
    throw Error(ErrorKind::kUsage, std::to_string(coefficients.identity.size()) +
                                       " identity weights for an evaluation of " +
                                       std::to_string(identity_modes) + " modes");
  if (coefficients.expressions.size() > static_cast<std::size_t>(expression_count))
    throw Error(ErrorKind::kUsage, std::to_string(coefficients.expressions.size()) +
                                       " expression weights for a rig of " + std::to_string(expression_count) +
                                       " expressions");
  std::vector<float> stacked(identity_modes + expression_count, 0.0f);
  std::copy(coefficients.identity.begin(), coefficients.identity.end(), stacked.begin());
  std::copy(coefficients.expressions.begin(), coefficients.expressions.end(), stacked.begin() + identity_modes);
  return stacked;
}

void check_subset(const std::vector<int>& subset, int vertex_count) {
  for (std::size_t i = 0; i < subset.size(); ++i)
    if (subset[i] < 0 || subset[i] >= vertex_count)
      throw Error(ErrorKind::kUsage, "subset[" + std::to_string(i) + "] = " + std::to_string(subset[i]) +
                                         " is not a vertex (the rig has " + std::to_string(vertex_count) + ")");
}

// The pose and intrinsics as the kernel and twin take them: R computed in double, then rounded once.
struct FloatCamera {
  float pose[12];       // [R | t] row-major
  float intrinsics[6];  // fx, fy, cx, cy, k1, k2
};

FloatCamera float_camera(const Pose& pose, const Intrinsics& camera) {
  FloatCamera f{};
  const Mat3 r = pose.matrix();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) f.pose[4 * row + col] = static_cast<float>(r[row][col]);
    f.pose[4 * row + 3] = static_cast<float>(pose.translation[row]);
  }
  const Distortion d = camera.distortion.value_or(Distortion{});
  const double k[6] = {camera.fx, camera.fy, camera.cx, camera.cy, d.k1, d.k2};
  for (int i = 0; i < 6; ++i) f.intrinsics[i] = static_cast<float>(k[i]);
  return f;
}

int default_vertices_per_item(const compute::DeviceInfo& device) {
  // CPU (PoCL): long contiguous runs per shape let the prefetchers follow all 103 shape streams; 64 was
  // the fastest in bench/rig_eval. GPU: 16-byte loads per lane, which coalesce across a warp.
  return device.is_gpu ? 4 : 64;
}

}  // namespace

const float* stacked_shape(const Rig& rig, int identity_modes, int s) {
  const std::size_t values = 3 * std::size_t(rig.vertex_count);
  return s < identity_modes ? rig.identity_deltas.data() + s * values
                            : rig.expression_deltas.data() + (s - identity_modes) * values;
}

RigEvaluator::RigEvaluator(compute::Context& context, const Rig& rig, int identity_modes, RigKernelShape shape)
    : context_(context),
      vertex_count_(rig.vertex_count),
      expression_count_(rig.expression_count()),
      identity_modes_(identity_modes),
      shape_stride_(3 * padded(rig.vertex_count)),
      shape_(shape) {
  check_rig(rig, identity_modes);
  if (shape_.vertices_per_item == 0) shape_.vertices_per_item = default_vertices_per_item(context.device());
  const int per_item = shape_.vertices_per_item;
  if (per_item != 4 && per_item != 8 && per_item != 16 && per_item != 32 && per_item != 64)
    throw Error(ErrorKind::kUsage, "vertices_per_item must be 4, 8, 16, 32 or 64, not " +
                                       std::to_string(shape_.vertices_per_item));
  if (shape_.work_group_size < 0)
    throw Error(ErrorKind::kUsage, "work_group_size must not be negative");

  const std::size_t values = static_cast<std::size_t>(vertex_count_) * 3;
  const int shape_count = identity_modes_ + expression_count_;
  std::vector<float> neutral(shape_stride_, 0.0f);
  std::copy(rig.neutral.begin(), rig.neutral.end(), neutral.begin());
  std::vector<float> deltas(static_cast<std::size_t>(std::max(shape_count, 1)) * shape_stride_, 0.0f);
  for (int s = 0; s < shape_count; ++s) {
    const float* source = stacked_shape(rig, identity_modes_, s);
    std::copy(source, source + values, deltas.begin() + static_cast<std::size_t>(s) * shape_stride_);
  }

  cl_int status = CL_SUCCESS;
  const cl::Context& cl_context = context_.context();
  neutral_ = cl::Buffer(cl_context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, neutral.size() * sizeof(float),
                        neutral.data(), &status);
  compute::check(status, "uploading the rig's neutral");
  deltas_ = cl::Buffer(cl_context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, deltas.size() * sizeof(float),
                       deltas.data(), &status);
  compute::check(status, "uploading the rig's deltas");
  coefficients_ = cl::Buffer(cl_context, CL_MEM_READ_ONLY, std::max(shape_count, 1) * sizeof(float), nullptr,
                             &status);
  compute::check(status, "allocating the rig coefficients");
  shapes_ = cl::Buffer(cl_context, CL_MEM_READ_ONLY, std::max(shape_count, 1) * sizeof(int), nullptr, &status);
  compute::check(status, "allocating the rig's shape list");
  base_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, shape_stride_ * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the rig's identity part");
  reserve_outputs(padded(vertex_count_));

  const std::string options = "-DRIG_VERTICES_PER_ITEM=" + std::to_string(per_item);
  kernel_ = context_.kernel("rig.cl", "rig_evaluate", options);
  subset_kernel_ = context_.kernel("rig.cl", "rig_evaluate_subset", options);
}

void RigEvaluator::reserve_outputs(int count) {
  if (count <= output_capacity_) return;
  cl_int status = CL_SUCCESS;
  const cl::Context& cl_context = context_.context();
  rig_positions_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, 3 * sizeof(float) * count, nullptr, &status);
  compute::check(status, "allocating rig positions");
  camera_positions_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, 3 * sizeof(float) * count, nullptr, &status);
  compute::check(status, "allocating camera positions");
  pixels_ = cl::Buffer(cl_context, CL_MEM_READ_WRITE, 2 * sizeof(float) * count, nullptr, &status);
  compute::check(status, "allocating pixels");
  output_capacity_ = count;
}

void RigEvaluator::evaluate(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera,
                            const std::vector<int>& subset) {
  const std::vector<float> stacked = stacked_coefficients(identity_modes_, expression_count_, coefficients);
  check_subset(subset, vertex_count_);
  // The neutral plus the identity part is kept while the identity stays (a shot's tracking); only the nonzero
  // shapes are added (kernels/rig.cl: the same bits as adding all).
  const std::vector<float> identity(stacked.begin(), stacked.begin() + identity_modes_);
  const auto nonzero = [&](int first, int end, std::vector<int>& shapes, std::vector<float>& values) {
    shapes.clear();
    values.clear();
    for (int s = first; s < end; ++s)
      if (stacked[s] != 0.0f) {
        shapes.push_back(s);
        values.push_back(stacked[s]);
      }
  };
  std::vector<int> shapes;
  std::vector<float> values;
  last_kernel_ms_ = 0;
  if (!base_ready_ || identity != base_identity_) {
    nonzero(0, identity_modes_, shapes, values);
    run(neutral_, shapes, values, pose, camera, {});
    compute::check(context_.queue().enqueueCopyBuffer(rig_positions_, base_, 0, 0, sizeof(float) * shape_stride_),
                   "keeping the rig's identity part", "rig_evaluate");
    base_identity_ = identity;
    base_ready_ = true;
  }
  nonzero(identity_modes_, identity_modes_ + expression_count_, shapes, values);
  run(base_, shapes, values, pose, camera, subset);
}

void RigEvaluator::run(const cl::Buffer& base, const std::vector<int>& shapes, const std::vector<float>& values,
                       const Pose& pose, const Intrinsics& camera, const std::vector<int>& subset) {
  const FloatCamera f = float_camera(pose, camera);
  cl_float16 pose_arg{};
  std::copy(f.pose, f.pose + 12, pose_arg.s);
  cl_float8 camera_arg{};
  std::copy(f.intrinsics, f.intrinsics + 6, camera_arg.s);

  const cl::CommandQueue& queue = context_.queue();
  if (!shapes.empty()) {
    compute::check(queue.enqueueWriteBuffer(shapes_, CL_TRUE, 0, shapes.size() * sizeof(int), shapes.data()),
                   "writing the rig's shape list");
    compute::check(queue.enqueueWriteBuffer(coefficients_, CL_TRUE, 0, values.size() * sizeof(float),
                                            values.data()),
                   "writing the rig coefficients");
  }
  const int shape_count = static_cast<int>(shapes.size());

  const bool full = subset.empty();
  const int count = full ? vertex_count_ : static_cast<int>(subset.size());
  cl::Kernel& kernel = full ? kernel_ : subset_kernel_;
  const char* name = full ? "rig_evaluate" : "rig_evaluate_subset";
  reserve_outputs(count);

  int arg = 0;
  kernel.setArg(arg++, base);
  kernel.setArg(arg++, deltas_);
  kernel.setArg(arg++, shapes_);
  kernel.setArg(arg++, coefficients_);
  kernel.setArg(arg++, shape_count);
  kernel.setArg(arg++, shape_stride_);
  if (full) {
    kernel.setArg(arg++, vertex_count_);
  } else {
    if (count > subset_capacity_) {
      cl_int status = CL_SUCCESS;
      subset_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, count * sizeof(int), nullptr, &status);
      compute::check(status, "allocating the vertex subset", name);
      subset_capacity_ = count;
    }
    compute::check(queue.enqueueWriteBuffer(subset_, CL_TRUE, 0, count * sizeof(int), subset.data()),
                   "writing the vertex subset", name);
    kernel.setArg(arg++, subset_);
    kernel.setArg(arg++, count);
  }
  kernel.setArg(arg++, pose_arg);
  kernel.setArg(arg++, camera_arg);
  kernel.setArg(arg++, rig_positions_);
  kernel.setArg(arg++, camera_positions_);
  kernel.setArg(arg++, pixels_);

  const int items = full ? (count + shape_.vertices_per_item - 1) / shape_.vertices_per_item : count;
  const int group = shape_.work_group_size;
  const cl::NDRange global(group > 0 ? (items + group - 1) / group * group : items);
  const cl::NDRange local = group > 0 ? cl::NDRange(group) : cl::NullRange;
  cl::Event event;
  evaluated_count_ = 0;
  if (items > 0) {
    compute::check(queue.enqueueNDRangeKernel(kernel, cl::NullRange, global, local, nullptr, &event),
                   "enqueueing the rig evaluation", name);
    compute::check(event.wait(), "running the rig evaluation", name);
    last_kernel_ms_ += compute::elapsed_ms(event);
  }
  evaluated_count_ = count;
}

RigEvaluation RigEvaluator::read() const {
  RigEvaluation result;
  const std::size_t n = evaluated_count_;
  result.rig_positions.resize(3 * n);
  result.camera_positions.resize(3 * n);
  result.pixels.resize(2 * n);
  if (n == 0) return result;
  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueReadBuffer(rig_positions_, CL_TRUE, 0, 3 * n * sizeof(float),
                                         result.rig_positions.data()),
                 "reading rig positions");
  compute::check(queue.enqueueReadBuffer(camera_positions_, CL_TRUE, 0, 3 * n * sizeof(float),
                                         result.camera_positions.data()),
                 "reading camera positions");
  compute::check(queue.enqueueReadBuffer(pixels_, CL_TRUE, 0, 2 * n * sizeof(float), result.pixels.data()),
                 "reading pixels");
  return result;
}

RigEvaluation evaluate_rig_twin(const Rig& rig, int identity_modes, const RigCoefficients& coefficients,
                                const Pose& pose, const Intrinsics& camera, const std::vector<int>& subset) {
  check_rig(rig, identity_modes);
  const std::vector<float> stacked = stacked_coefficients(identity_modes, rig.expression_count(), coefficients);
  check_subset(subset, rig.vertex_count);
  const FloatCamera f = float_camera(pose, camera);

  const bool full = subset.empty();
  const std::size_t n = full ? rig.vertex_count : subset.size();
  const std::size_t values = static_cast<std::size_t>(rig.vertex_count) * 3;
  RigEvaluation result;
  std::vector<float>& x = result.rig_positions;
  x.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t v = full ? i : subset[i];
    std::copy(&rig.neutral[3 * v], &rig.neutral[3 * v] + 3, &x[3 * i]);
  }
  // Shape by shape, each sum in the kernel's order: neutral, identity modes, expressions.
  for (std::size_t s = 0; s < stacked.size(); ++s) {
    const float c = stacked[s];
    const float* delta = stacked_shape(rig, identity_modes, static_cast<int>(s));
    if (full) {
      for (std::size_t j = 0; j < values; ++j) x[j] = x[j] + c * delta[j];
    } else {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 3; ++k) x[3 * i + k] = x[3 * i + k] + c * delta[3 * subset[i] + k];
    }
  }

  result.camera_positions.resize(3 * n);
  result.pixels.resize(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    fl_to_camera(f.pose, &x[3 * i], &result.camera_positions[3 * i]);
    fl_project(f.intrinsics, &result.camera_positions[3 * i], &result.pixels[2 * i]);
  }
  return result;
}

}  // namespace facelab
