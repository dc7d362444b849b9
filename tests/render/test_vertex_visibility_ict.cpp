// Vertex visibility on the ICT head (DESIGN.md §5): Embree ray casting and back-face culling against a
// brute-force reference (every segment against every opaque triangle, Möller–Trumbore in double) on the
// face region, ibug68 and the jaw contours, at a 60° yaw profile and near-frontal; the refit against a
// fresh build; the rig's opaque triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/vertex_visibility.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Rig& ict_rig() {
  static const Rig rig = [] {
    RigLoadOptions options;
    options.identity_modes = 0;
    return load_rig(test::ict_rig_path(), options);
  }();
  return rig;
}

// The neutral head turned by `yaw_deg` about the camera's vertical axis, its face region centred 60 cm in
// front of the camera.
std::vector<float> camera_positions(const Rig& rig, double yaw_deg) {
  const RigRegion& face = rig.region("face");
  Vec3 centre{0, 0, 0};
  for (int v = face.first_vertex; v <= face.last_vertex; ++v)
    for (int k = 0; k < 3; ++k) centre[k] += rig.neutral[3 * v + k];
  for (double& c : centre) c /= face.last_vertex - face.first_vertex + 1;
  Pose pose;
  pose.rotation = {0, yaw_deg * kPi / 180, 0};
  const Mat3 r = pose.matrix();
  for (int row = 0; row < 3; ++row)
    pose.translation[row] =
        (row == 2 ? 60.0 : 0.0) - (r[row][0] * centre[0] + r[row][1] * centre[1] + r[row][2] * centre[2]);
  return evaluate_rig_twin(rig, 0, {}, pose, Intrinsics::from_fov_y(30, 1920, 1080)).camera_positions;
}

// The face region, ibug68 (both jaw variants) and every jaw contour candidate, each once.
std::vector<int> query_vertices(const Rig& rig) {
  std::set<int> vertices;
  const RigRegion& face = rig.region("face");
  for (int v = face.first_vertex; v <= face.last_vertex; ++v) vertices.insert(v);
  for (const auto& [name, ids] : rig.landmarks) vertices.insert(ids.begin(), ids.end());
  for (const auto& [name, contour] : rig.contours)
    for (const auto& candidates : contour) vertices.insert(candidates.begin(), candidates.end());
  return {vertices.begin(), vertices.end()};
}

using Point = std::array<double, 3>;

Point vertex(const std::vector<float>& positions, int v) {
  return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
}
Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point cross(const Point& a, const Point& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// An occluder triangle prepared for Möller–Trumbore: corner a, edges b − a and c − a, in double.
struct ReferenceTriangle {
  std::array<int, 3> corners;
  Point a, e1, e2;
  double nearest_z;  // of the corners
};

// Does the segment from the origin to t = kVisibilityRayEnd along `direction` cross the triangle?
bool segment_hits(const Point& direction, const ReferenceTriangle& triangle) {
  const Point p = cross(direction, triangle.e2);
  const double det = dot(triangle.e1, p);
  if (det == 0) return false;
  const double inverse = 1.0 / det;
  const Point s = sub({0, 0, 0}, triangle.a);
  const double u = dot(s, p) * inverse;
  if (u < 0 || u > 1) return false;
  const Point q = cross(s, triangle.e1);
  const double v = dot(direction, q) * inverse;
  if (v < 0 || u + v > 1) return false;
  const double t = dot(triangle.e2, q) * inverse;
  return t > 0 && t < kVisibilityRayEnd;
}

// Every query segment against every occluder except the vertex's own triangles. A triangle wholly
// farther than the vertex cannot cross its segment (every point of which is nearer), so it is skipped
// before the exact test: that saves most of the time and changes no answer.
std::vector<std::uint8_t> brute_force_visible(const Rig& rig, const std::vector<float>& positions,
                                              const std::vector<std::int32_t>& occluders,
                                              const std::vector<int>& vertices) {
  std::vector<ReferenceTriangle> triangles;
  for (std::int32_t t : occluders) {
    const std::int32_t* corner = &rig.triangles[3 * t];
    const Point a = vertex(positions, corner[0]);
    const Point b = vertex(positions, corner[1]), c = vertex(positions, corner[2]);
    triangles.push_back(
        {{corner[0], corner[1], corner[2]}, a, sub(b, a), sub(c, a), std::min({a[2], b[2], c[2]})});
  }
  std::vector<std::uint8_t> visible;
  for (int v : vertices) {
    const Point direction = vertex(positions, v);
    bool hidden = false;
    for (std::size_t i = 0; i < triangles.size() && !hidden; ++i) {
      const std::array<int, 3>& corner = triangles[i].corners;
      if (corner[0] == v || corner[1] == v || corner[2] == v) continue;
      if (direction[2] > 0 && triangles[i].nearest_z >= direction[2]) continue;
      hidden = segment_hits(direction, triangles[i]);
    }
    visible.push_back(!hidden);
  }
  return visible;
}

// Area-weighted vertex normals (the cross product's length is twice the area).
std::vector<float> vertex_normals(const Rig& rig, const std::vector<float>& positions) {
  std::vector<double> sum(positions.size(), 0.0);
  for (int t = 0; t < rig.triangle_count(); ++t) {
    const std::int32_t* corner = &rig.triangles[3 * t];
    const Point n = cross(sub(vertex(positions, corner[1]), vertex(positions, corner[0])),
                          sub(vertex(positions, corner[2]), vertex(positions, corner[0])));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) sum[3 * corner[k] + c] += n[c];
  }
  return {sum.begin(), sum.end()};
}

int count_differences(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  int differences = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differences += a[i] != b[i];
  return differences;
}

struct Comparison {
  int queried = 0, hidden = 0;      // by the reference
  int ray_cast = 0, back_face = 0;  // vertices each method classifies differently from the reference
};

Comparison compare_with_brute_force(double yaw_deg) {
  const Rig& rig = ict_rig();
  const std::vector<float> positions = camera_positions(rig, yaw_deg);
  const std::vector<std::int32_t> occluders = opaque_triangles(rig);
  const std::vector<int> vertices = query_vertices(rig);
  VertexVisibility visibility(rig.triangles, rig.vertex_count, occluders);
  visibility.update(positions);
  const std::vector<std::uint8_t> reference = brute_force_visible(rig, positions, occluders, vertices);
  Comparison c;
  c.queried = static_cast<int>(vertices.size());
  for (std::uint8_t v : reference) c.hidden += !v;
  c.ray_cast = count_differences(visibility.visible(vertices), reference);
  c.back_face =
      count_differences(visible_by_normal(positions, vertex_normals(rig, positions), vertices), reference);
  std::printf("yaw %g°: %d vertices, %d hidden; differ from brute force: ray cast %d, back-face %d\n", yaw_deg,
              c.queried, c.hidden, c.ray_cast, c.back_face);
  return c;
}

// Grazing segments (along an edge shared by two triangles) may fall either way in float and in double.
constexpr int kGrazingAllowance = 3;

TEST(IctVertexVisibility, RayCastingMatchesBruteForceOnAProfile) {
  const Comparison c = compare_with_brute_force(60);
  EXPECT_GT(c.hidden, c.queried / 10) << "a profile should hide a good part of the face";
  EXPECT_LE(c.ray_cast, kGrazingAllowance);
}

TEST(IctVertexVisibility, BackFaceCullingIsWrongMoreOftenOnAProfile) {
  const Comparison c = compare_with_brute_force(60);
  EXPECT_GT(c.back_face, 10 * std::max(c.ray_cast, 1));
}

TEST(IctVertexVisibility, RayCastingMatchesBruteForceNearFrontal) {
  const Comparison c = compare_with_brute_force(1);
  EXPECT_LE(c.ray_cast, kGrazingAllowance);
}

// Refit: building at one pose and refitting to another answers as a fresh build at the second pose.
TEST(IctVertexVisibility, RefitAgreesWithAFreshBuild) {
  const Rig& rig = ict_rig();
  const std::vector<std::int32_t> occluders = opaque_triangles(rig);
  const std::vector<int> vertices = query_vertices(rig);
  VertexVisibility refitted(rig.triangles, rig.vertex_count, occluders);
  refitted.update(camera_positions(rig, 1));
  const std::vector<std::uint8_t> frontal = refitted.visible(vertices);
  refitted.update(camera_positions(rig, 60));
  VertexVisibility fresh(rig.triangles, rig.vertex_count, occluders);
  fresh.update(camera_positions(rig, 60));
  const std::vector<std::uint8_t> profile = fresh.visible(vertices);
  EXPECT_EQ(refitted.visible(vertices), profile);
  EXPECT_GT(count_differences(frontal, profile), 100) << "the poses should differ for the test to mean much";
}

TEST(IctVertexVisibility, OpaqueTrianglesAreTheSolidRegions) {
  const Rig& rig = ict_rig();
  std::vector<std::int32_t> expected;
  for (const char* name : {"face", "head_neck", "mouth_socket", "eye_socket_left", "eye_socket_right",
                           "gums_tongue", "teeth", "eyeball_left", "eyeball_right"}) {
    const RigRegion& region = rig.region(name);
    for (int t = rig.first_triangle[region.first_face]; t < rig.first_triangle[region.last_face + 1]; ++t)
      expected.push_back(t);
  }
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(opaque_triangles(rig), expected);
}

}  // namespace
}  // namespace facelab
