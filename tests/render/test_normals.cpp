// Vertex normals on meshes built here: the vertex→triangle rows, the kernel against its twin, and the twin
// against geometry whose normals are known (a flat grid, a sphere), with a negative control.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "facelab/error.h"
#include "facelab/normals.h"

namespace facelab {
namespace {

struct Mesh {
  std::vector<float> positions;
  std::vector<std::int32_t> triangles;
  int vertex_count() const { return static_cast<int>(positions.size() / 3); }
};

// n × n quads in the z = 0 plane, wound counter-clockwise seen from +z, with jittered interior heights
// when `bumps` is set.
Mesh grid(int n, float bumps = 0.0f) {
  Mesh mesh;
  std::mt19937 random(3);
  std::uniform_real_distribution<float> height(-bumps, bumps);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) mesh.positions.insert(mesh.positions.end(), {float(i), float(j), height(random)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.triangles.insert(mesh.triangles.end(), {a, a + 1, a + n + 2, a, a + n + 2, a + n + 1});
    }
  return mesh;
}

// A UV sphere of radius 2 around (1, −1, 5), wound so that the triangles face outward.
Mesh sphere(int rings, int segments) {
  Mesh mesh;
  const float centre[3] = {1.0f, -1.0f, 5.0f};
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
      const double d[3] = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
      for (int c = 0; c < 3; ++c) mesh.positions.push_back(static_cast<float>(centre[c] + 2.0 * d[c]));
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      const int c = a + segments, d = b + segments;
      if (r > 0) mesh.triangles.insert(mesh.triangles.end(), {a, c, b});
      if (r < rings - 1) mesh.triangles.insert(mesh.triangles.end(), {b, c, d});
    }
  return mesh;
}

std::vector<float> on_device(const Mesh& mesh, const VertexTriangles& rows) {
  compute::Context context;
  NormalsKernel kernel(context, mesh.triangles, mesh.vertex_count(), rows);
  cl_int status = CL_SUCCESS;
  std::vector<float> positions = mesh.positions;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, positions.size() * sizeof(float),
                    positions.data(), &status);
  compute::check(status, "uploading test positions");
  kernel.compute(buffer);
  return kernel.read();
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(double(a[i]) - b[i]));
  return worst;
}

TEST(VertexTriangles, RowsListIncidentTrianglesInIncreasingId) {
  const Mesh mesh = grid(3);
  const VertexTriangles rows = build_vertex_triangles(mesh.triangles, mesh.vertex_count());
  ASSERT_EQ(rows.offsets.size(), 17u);
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    for (int r = rows.offsets[v]; r < rows.offsets[v + 1]; ++r) {
      const std::int32_t* t = &mesh.triangles[3 * rows.triangles[r]];
      EXPECT_TRUE(t[0] == v || t[1] == v || t[2] == v) << "vertex " << v << " row " << r;
      if (r > rows.offsets[v]) {
        EXPECT_LT(rows.triangles[r - 1], rows.triangles[r]);
      }
    }
  }
  EXPECT_EQ(rows.offsets.back(), 3 * 18);
}

TEST(VertexTriangles, SubsetLeavesOtherVerticesEmpty) {
  const Mesh mesh = grid(3);
  const VertexTriangles rows = build_vertex_triangles(mesh.triangles, mesh.vertex_count(), {5, 0});
  EXPECT_EQ(rows.offsets.back(), 6);
  EXPECT_EQ(rows.offsets[15 + 1] - rows.offsets[15], 0);  // the far corner is on neither triangle
  const std::vector<float> normals = compute_normals_twin(mesh.positions, mesh.triangles, rows);
  EXPECT_EQ(normals[3 * 15 + 0], 0.0f);
  EXPECT_EQ(normals[3 * 15 + 1], 0.0f);
  EXPECT_EQ(normals[3 * 15 + 2], 0.0f);
}

TEST(VertexTriangles, VertexOutOfRangeIsAValidationError) {
  Mesh mesh = grid(2);
  mesh.triangles[4] = 99;
  try {
    build_vertex_triangles(mesh.triangles, mesh.vertex_count());
    FAIL() << "expected Error(kValidation)";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  }
}

TEST(Normals, KernelMatchesTheTwinOnABumpyGrid) {
  const Mesh mesh = grid(40, 0.4f);
  const VertexTriangles rows = build_vertex_triangles(mesh.triangles, mesh.vertex_count());
  EXPECT_LE(max_abs_diff(on_device(mesh, rows), compute_normals_twin(mesh.positions, mesh.triangles, rows)), 1e-6);
}

TEST(Normals, KernelMatchesTheTwinOnASubsetWithEmptyRows) {
  const Mesh mesh = sphere(12, 20);
  std::vector<std::int32_t> half;
  for (int t = 0; t < static_cast<int>(mesh.triangles.size() / 3); t += 2) half.push_back(t);
  const VertexTriangles rows = build_vertex_triangles(mesh.triangles, mesh.vertex_count(), half);
  EXPECT_LE(max_abs_diff(on_device(mesh, rows), compute_normals_twin(mesh.positions, mesh.triangles, rows)), 1e-6);
}

TEST(Normals, FlatGridPointsAlongPlusZ) {
  const Mesh mesh = grid(5);
  const std::vector<float> normals = on_device(mesh, build_vertex_triangles(mesh.triangles, mesh.vertex_count()));
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    EXPECT_NEAR(normals[3 * v + 0], 0.0f, 1e-7) << v;
    EXPECT_NEAR(normals[3 * v + 1], 0.0f, 1e-7) << v;
    EXPECT_NEAR(normals[3 * v + 2], 1.0f, 1e-7) << v;
  }
}

TEST(Normals, SpherePointsOutward) {
  const Mesh mesh = sphere(24, 32);
  const std::vector<float> normals = on_device(mesh, build_vertex_triangles(mesh.triangles, mesh.vertex_count()));
  double worst = 1;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double radial[3] = {(mesh.positions[3 * v] - 1.0) / 2, (mesh.positions[3 * v + 1] + 1.0) / 2,
                              (mesh.positions[3 * v + 2] - 5.0) / 2};
    worst = std::min(worst, radial[0] * normals[3 * v] + radial[1] * normals[3 * v + 1] + radial[2] * normals[3 * v + 2]);
  }
  EXPECT_GT(worst, 0.99);
}

// Area weighting: a vertex shared by a large and a small triangle at right angles leans to the large one.
TEST(Normals, LargerTriangleWeighsMore) {
  Mesh mesh;
  mesh.positions = {0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 1, 0, -1, 0};
  mesh.triangles = {0, 1, 2, 0, 3, 4};  // normals +z (area 8) and +x (area 0.5)
  const std::vector<float> n =
      compute_normals_twin(mesh.positions, mesh.triangles, build_vertex_triangles(mesh.triangles, 5));
  EXPECT_NEAR(n[0], 1.0 / std::sqrt(257.0), 1e-6);
  EXPECT_NEAR(n[2], 16.0 / std::sqrt(257.0), 1e-6);
}

// Negative control: one vertex moved by 1% of an edge is caught by the kernel-vs-twin tolerance.
TEST(Normals, ComparisonCatchesAMovedVertex) {
  const Mesh mesh = grid(10, 0.2f);
  const VertexTriangles rows = build_vertex_triangles(mesh.triangles, mesh.vertex_count());
  Mesh moved = mesh;
  moved.positions[3 * 60 + 2] += 0.01f;
  EXPECT_GT(max_abs_diff(on_device(mesh, rows), compute_normals_twin(moved.positions, moved.triangles, rows)), 1e-6);
}

}  // namespace
}  // namespace facelab
