#include "facelab/normal_derivatives.h"

#include <algorithm>

#include "facelab/error.h"
#include "shared/linearize.h"
#include "shared/normals.h"

namespace facelab {
namespace {

constexpr const char* kKernel = "vertex_normal_derivatives";

}  // namespace

NormalDerivativesKernel::NormalDerivativesKernel(compute::Context& context, const std::vector<std::int32_t>& triangles,
                                                 int vertex_count, const VertexTriangles& adjacency)
    : context_(context), adjacency_(adjacency), vertex_count_(vertex_count) {
  if (adjacency.offsets.size() != static_cast<std::size_t>(vertex_count) + 1)
    throw Error(ErrorKind::kValidation, "vertex→triangle rows for " + std::to_string(adjacency.offsets.size() - 1) +
                                            " vertices, not " + std::to_string(vertex_count))
        .kernel(kKernel);
  triangles_ = compute::upload(context, triangles, "the triangles");
  triangles_host_ = triangles;
  offsets_ = compute::upload(context, adjacency.offsets, "the vertex→triangle offsets");
  incident_ = compute::upload(context, adjacency.triangles, "the vertex→triangle lists");
  cl_int status = CL_SUCCESS;
  frame_ = cl::Buffer(context.context(), CL_MEM_READ_ONLY, FL_FRAME_FLOATS * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the frame constants", kKernel);
  const std::string lanes = "-DFL_LANES=" + std::to_string(column_lanes(context.device()));
  motion_kernel_ = context_.kernel("normal_derivatives.cl", "vertex_motions", lanes);
  kernel_ = context_.kernel("normal_derivatives.cl", kKernel, lanes);
  set_vertices({});
}

void NormalDerivativesKernel::set_vertices(const std::vector<int>& vertices) {
  std::vector<std::uint8_t> corner(std::max(vertex_count_, 1), 0);
  for (int v : vertices) {
    if (v < 0 || v >= vertex_count_)
      throw Error(ErrorKind::kValidation, "vertex " + std::to_string(v) + " is not one of the " +
                                              std::to_string(vertex_count_))
          .kernel(kKernel);
    for (int r = adjacency_.offsets[v]; r < adjacency_.offsets[v + 1]; ++r)
      for (int k = 0; k < 3; ++k) corner[triangles_host_[3 * std::size_t(adjacency_.triangles[r]) + k]] = 1;
  }
  corner_list_.clear();
  for (int v = 0; v < vertex_count_; ++v)
    if (corner[v]) corner_list_.push_back(v);
  vertices_list_ = vertices;
  vertices_ = compute::upload(context_, vertices_list_, "the differentiated vertices");
  corner_list_buffer_ = compute::upload(context_, corner_list_, "the differentiated triangles' corners");
}

void NormalDerivativesKernel::compute(const cl::Buffer& positions, const NormalsKernel& normals,
                                      const cl::Buffer& deltas, int shapes, const ColumnTable& table,
                                      const Pose& pose) {
  const cl::CommandQueue& queue = context_.queue();
  const int columns = table.count();
  // Only the listed vertices' rows of the geometric columns are written: the rows the samples read.
  compute::reserve(context_, derivatives_, derivatives_bytes_,
                   sizeof(float) * 6 * std::size_t(std::max(vertex_count_, 1)) * fl_column_stride(std::max(columns, 1)),
                   "the normal derivatives", kKernel);
  compute::write(context_, column_table_, column_table_bytes_, table.columns, "the column table", kKernel);
  compute::write(context_, column_coefficients_, column_coefficients_bytes_, table.coefficients,
                 "the column coefficients", kKernel);
  compute::write(context_, geometric_blocks_, geometric_blocks_bytes_, table.geometric_blocks(),
                 "the geometric column blocks", kKernel);
  const auto constants = frame_constants(pose, Intrinsics{}, 0.0f, KeyLight{});
  compute::check(queue.enqueueWriteBuffer(frame_, CL_TRUE, 0, sizeof(float) * constants.size(), constants.data()),
                 "writing the frame constants", kKernel);
  const int list_count = static_cast<int>(vertices_list_.size());
  last_kernel_ms_ = 0;
  if (list_count == 0 || columns == 0) return;
  const auto run = [&](cl::Kernel& kernel, int count, const char* name) {
    cl::Event event;
    const std::size_t items = (std::size_t(count) + 63) / 64 * 64;
    compute::check(queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(items), cl::NDRange(64), nullptr,
                                              &event),
                   std::string("enqueueing ") + name, name);
    compute::check(event.wait(), std::string("running ") + name, name);
    last_kernel_ms_ += compute::elapsed_ms(event);
  };
  int arg = 0;
  motion_kernel_.setArg(arg++, corner_list_buffer_);
  motion_kernel_.setArg(arg++, static_cast<int>(corner_list_.size()));
  motion_kernel_.setArg(arg++, deltas);
  motion_kernel_.setArg(arg++, shapes);
  motion_kernel_.setArg(arg++, column_table_);
  motion_kernel_.setArg(arg++, column_coefficients_);
  motion_kernel_.setArg(arg++, geometric_blocks_);
  motion_kernel_.setArg(arg++, columns);
  motion_kernel_.setArg(arg++, frame_);
  motion_kernel_.setArg(arg++, derivatives_);
  run(motion_kernel_, static_cast<int>(corner_list_.size()), "vertex_motions");
  arg = 0;
  kernel_.setArg(arg++, positions);
  kernel_.setArg(arg++, triangles_);
  kernel_.setArg(arg++, normals.normals());
  kernel_.setArg(arg++, normals.lengths());
  kernel_.setArg(arg++, offsets_);
  kernel_.setArg(arg++, incident_);
  kernel_.setArg(arg++, vertices_);
  kernel_.setArg(arg++, list_count);
  kernel_.setArg(arg++, geometric_blocks_);
  kernel_.setArg(arg++, columns);
  kernel_.setArg(arg++, derivatives_);
  run(kernel_, list_count, kKernel);
}

std::vector<float> normal_derivatives_twin(const std::vector<float>& positions,
                                           const std::vector<std::int32_t>& triangles,
                                           const VertexTriangles& adjacency, const std::vector<int>& vertices,
                                           const std::vector<float>& deltas, int shapes,
                                           const ColumnTable& table, const Pose& pose) {
  const int vertex_count = static_cast<int>(adjacency.offsets.size()) - 1;
  const int stride = fl_column_stride(table.count());
  std::vector<float> out(6 * std::size_t(vertex_count) * stride, 0.0f);
  const auto frame = frame_constants(pose, Intrinsics{}, 0.0f, KeyLight{});
  for (int column = 0; column < table.count(); ++column) {
    if (table.columns[4 * column] != FL_COLUMN_GEOMETRIC) continue;
    const int shape_a = table.columns[4 * column + 2], shape_b = table.columns[4 * column + 3];
    const float coef_a = table.coefficients[2 * column], coef_b = table.coefficients[2 * column + 1];
    for (int v : vertices) {
      float sum[3] = {0.0f, 0.0f, 0.0f}, dsum[3] = {0.0f, 0.0f, 0.0f}, normal[3];
      for (int r = adjacency.offsets[v]; r < adjacency.offsets[v + 1]; ++r) {
        const std::int32_t* corner = &triangles[3 * std::size_t(adjacency.triangles[r])];
        float d[3][3];
        for (int k = 0; k < 3; ++k) {
          float delta[3];
          fl_shape_delta(deltas.data(), shapes, corner[k], shape_a, coef_a, shape_b, coef_b, delta);
          fl_rotate(frame.data(), delta, d[k]);
        }
        const float* p0 = &positions[3 * std::size_t(corner[0])];
        const float* p1 = &positions[3 * std::size_t(corner[1])];
        const float* p2 = &positions[3 * std::size_t(corner[2])];
        normals_add_triangle(p0, p1, p2, sum);
        float dface[3] = {0.0f, 0.0f, 0.0f};
        normals_add_triangle_derivative(p0, p1, p2, d[0], d[1], d[2], dface);
        for (int c = 0; c < 3; ++c) dsum[c] = dsum[c] + dface[c];
      }
      const float length = normals_normalise(sum, normal);
      float delta[3], entry[6];
      fl_shape_delta(deltas.data(), shapes, v, shape_a, coef_a, shape_b, coef_b, delta);
      fl_rotate(frame.data(), delta, entry);
      normals_normalise_derivative(normal, length, dsum, entry + 3);
      for (int c = 0; c < 6; ++c) out[fl_column_entry(v, c, column, stride)] = entry[c];
    }
  }
  return out;
}

}  // namespace facelab
