#include "facelab/normals.h"

#include <algorithm>
#include <string>

#include "facelab/error.h"
#include "shared/normals.h"

namespace facelab {
namespace {

void check_triangles(const std::vector<std::int32_t>& triangles, int vertex_count) {
  if (triangles.size() % 3 != 0)
    throw Error(ErrorKind::kValidation, "a triangle list of " + std::to_string(triangles.size()) +
                                            " ids is not a multiple of 3");
  for (std::size_t i = 0; i < triangles.size(); ++i)
    if (triangles[i] < 0 || triangles[i] >= vertex_count)
      throw Error(ErrorKind::kValidation, "triangle " + std::to_string(i / 3) + " names vertex " +
                                              std::to_string(triangles[i]) + " of a mesh of " +
                                              std::to_string(vertex_count));
}

cl::Buffer upload(compute::Context& context, const std::vector<std::int32_t>& values, const char* what) {
  cl_int status = CL_SUCCESS;
  // A zero-sized buffer is invalid in OpenCL: an empty list still gets one element.
  std::vector<std::int32_t> padded = values.empty() ? std::vector<std::int32_t>{0} : values;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                    padded.size() * sizeof(std::int32_t), padded.data(), &status);
  compute::check(status, std::string("uploading ") + what, "vertex_normals");
  return buffer;
}

}  // namespace

VertexTriangles build_vertex_triangles(const std::vector<std::int32_t>& triangles, int vertex_count,
                                       const std::vector<std::int32_t>& triangle_subset) {
  check_triangles(triangles, vertex_count);
  const int triangle_count = static_cast<int>(triangles.size() / 3);
  std::vector<std::int32_t> listed;
  if (triangle_subset.empty()) {
    listed.resize(triangle_count);
    for (int t = 0; t < triangle_count; ++t) listed[t] = t;
  } else {
    for (std::size_t i = 0; i < triangle_subset.size(); ++i)
      if (triangle_subset[i] < 0 || triangle_subset[i] >= triangle_count)
        throw Error(ErrorKind::kValidation, "triangle_subset[" + std::to_string(i) + "] = " +
                                                std::to_string(triangle_subset[i]) + " is not one of the " +
                                                std::to_string(triangle_count) + " triangles");
    listed = triangle_subset;
    std::sort(listed.begin(), listed.end());
    listed.erase(std::unique(listed.begin(), listed.end()), listed.end());
  }

  // A corner that repeats an earlier corner of its triangle adds nothing (its triangle has no area).
  auto distinct_corner = [&](std::int32_t t, int k) {
    const std::int32_t* c = &triangles[3 * static_cast<std::size_t>(t)];
    return (k < 1 || c[k] != c[0]) && (k < 2 || c[k] != c[1]);
  };
  VertexTriangles rows;
  rows.offsets.assign(vertex_count + 1, 0);
  for (std::int32_t t : listed)
    for (int k = 0; k < 3; ++k)
      if (distinct_corner(t, k)) ++rows.offsets[triangles[3 * static_cast<std::size_t>(t) + k] + 1];
  for (int v = 0; v < vertex_count; ++v) rows.offsets[v + 1] += rows.offsets[v];
  rows.triangles.resize(rows.offsets[vertex_count]);
  std::vector<std::int32_t> next(rows.offsets.begin(), rows.offsets.end() - 1);
  for (std::int32_t t : listed)
    for (int k = 0; k < 3; ++k)
      if (distinct_corner(t, k)) rows.triangles[next[triangles[3 * static_cast<std::size_t>(t) + k]]++] = t;
  return rows;
}

NormalsKernel::NormalsKernel(compute::Context& context, const std::vector<std::int32_t>& triangles,
                             int vertex_count, const VertexTriangles& adjacency)
    : context_(context), vertex_count_(vertex_count) {
  check_triangles(triangles, vertex_count);
  if (adjacency.offsets.size() != static_cast<std::size_t>(vertex_count) + 1)
    throw Error(ErrorKind::kValidation, "vertex→triangle rows for " +
                                            std::to_string(adjacency.offsets.size() - 1) +
                                            " vertices, not " + std::to_string(vertex_count));
  triangles_ = upload(context, triangles, "the triangles");
  offsets_ = upload(context, adjacency.offsets, "the vertex→triangle offsets");
  incident_ = upload(context, adjacency.triangles, "the vertex→triangle lists");
  cl_int status = CL_SUCCESS;
  normals_ = cl::Buffer(context.context(), CL_MEM_READ_WRITE, 3 * sizeof(float) * std::max(vertex_count, 1),
                        nullptr, &status);
  compute::check(status, "allocating the normals", "vertex_normals");
  lengths_ = cl::Buffer(context.context(), CL_MEM_READ_WRITE, sizeof(float) * std::max(vertex_count, 1), nullptr,
                        &status);
  compute::check(status, "allocating the normal lengths", "vertex_normals");
  kernel_ = context_.kernel("normals.cl", "vertex_normals");
}

void NormalsKernel::compute(const cl::Buffer& positions) {
  if (vertex_count_ == 0) return;
  int arg = 0;
  kernel_.setArg(arg++, positions);
  kernel_.setArg(arg++, triangles_);
  kernel_.setArg(arg++, offsets_);
  kernel_.setArg(arg++, incident_);
  kernel_.setArg(arg++, vertex_count_);
  kernel_.setArg(arg++, normals_);
  kernel_.setArg(arg++, lengths_);
  cl::Event event;
  compute::check(context_.queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(vertex_count_),
                                                       cl::NullRange, nullptr, &event),
                 "enqueueing the vertex normals", "vertex_normals");
  compute::check(event.wait(), "running the vertex normals", "vertex_normals");
  last_kernel_ms_ = compute::elapsed_ms(event);
}

std::vector<float> NormalsKernel::read() const {
  std::vector<float> normals(3 * static_cast<std::size_t>(vertex_count_));
  if (normals.empty()) return normals;
  compute::check(context_.queue().enqueueReadBuffer(normals_, CL_TRUE, 0, normals.size() * sizeof(float),
                                                    normals.data()),
                 "reading the normals", "vertex_normals");
  return normals;
}

std::vector<float> compute_normals_twin(const std::vector<float>& positions,
                                        const std::vector<std::int32_t>& triangles,
                                        const VertexTriangles& adjacency) {
  const std::size_t vertex_count = adjacency.offsets.empty() ? 0 : adjacency.offsets.size() - 1;
  if (positions.size() < 3 * vertex_count)
    throw Error(ErrorKind::kValidation, std::to_string(positions.size() / 3) + " positions for " +
                                            std::to_string(vertex_count) + " vertices");
  check_triangles(triangles, static_cast<int>(positions.size() / 3));
  std::vector<float> normals(3 * vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    float sum[3] = {0.0f, 0.0f, 0.0f};
    for (int r = adjacency.offsets[v]; r < adjacency.offsets[v + 1]; ++r) {
      const std::int32_t* c = &triangles[3 * static_cast<std::size_t>(adjacency.triangles[r])];
      normals_add_triangle(&positions[3 * c[0]], &positions[3 * c[1]], &positions[3 * c[2]], sum);
    }
    normals_normalise(sum, &normals[3 * v]);
  }
  return normals;
}

}  // namespace facelab
