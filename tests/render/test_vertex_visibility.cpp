// Vertex visibility by ray casting (DESIGN.md §5) on hand-made camera-space scenes: occluders in front hide
// a point, occluders behind or not listed do not, a vertex's own triangles never hide it, the refit follows
// moved positions; the key light's cast shadows from the same BVH; the back-face test; the opaque triangles of a
// rig's regions.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "facelab/error.h"
#include "facelab/rig.h"
#include "facelab/vertex_visibility.h"
#include "support/test_support.h"

namespace facelab {
namespace {

// Camera-space positions, one row per vertex, flattened as VertexVisibility takes them.
std::vector<float> flatten(const std::vector<std::array<float, 3>>& vertices) {
  std::vector<float> flat;
  for (const auto& v : vertices) flat.insert(flat.end(), v.begin(), v.end());
  return flat;
}

// Camera space (camera at the origin looking along +z). Vertex 0 is the queried point at depth 10 on its
// own small triangle 0 (vertices 0, 1, 2, facing the camera); triangle 1 (vertices 3, 4, 5) is a blocker
// at depth `blocker_z` across the line of sight, spanning x, y ∈ [−2, 2] around the axis.
struct Scene {
  std::vector<std::int32_t> triangles{0, 1, 2, 3, 4, 5};
  static constexpr int kVertexCount = 6;
  static constexpr int kPoint = 0;

  static std::vector<float> positions(float blocker_z, float blocker_shift_x = 0.0f) {
    const float s = blocker_shift_x;
    return flatten({{0, 0, 10},
                    {1, 0, 10},
                    {0, 1, 10},
                    {-2 + s, -2, blocker_z},
                    {2 + s, -2, blocker_z},
                    {s, 3, blocker_z}});
  }
};

bool is_visible(VertexVisibility& visibility, int vertex) { return visibility.visible({vertex}).at(0) == 1; }

TEST(VertexVisibility, AnOccluderInFrontHidesThePoint) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(5.0f));
  EXPECT_FALSE(is_visible(visibility, Scene::kPoint));
}

TEST(VertexVisibility, ATriangleThatIsNotAnOccluderDoesNotHideThePoint) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0});
  visibility.update(Scene::positions(5.0f));
  EXPECT_TRUE(is_visible(visibility, Scene::kPoint));
}

TEST(VertexVisibility, AnOccluderBehindThePointDoesNotHideIt) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(15.0f));
  EXPECT_TRUE(is_visible(visibility, Scene::kPoint));
}

// The segment stops short of the point by 1e-4 of its length: an occluder beyond that margin hides it,
// one within it does not (the point's own surface passes through the point).
TEST(VertexVisibility, TheSegmentEndsJustBeforeThePoint) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(10.0f * (1.0f - 2e-4f)));
  EXPECT_FALSE(is_visible(visibility, Scene::kPoint));
  visibility.update(Scene::positions(10.0f * (1.0f - 0.5e-4f)));
  EXPECT_TRUE(is_visible(visibility, Scene::kPoint));
}

// A silhouette vertex: its own triangles are seen edge-on, the line of sight grazing along them towards
// the camera. They must not hide it.
TEST(VertexVisibility, OwnTrianglesSeenEdgeOnDoNotHideTheVertex) {
  // Vertex 0 at (1, 0, 10); its fan (triangles 0–2) reaches 3 units towards the camera in planes that
  // contain the line of sight (through (0.7, 0, 7)) or tilt from it by up to 1e-3.
  const std::vector<float> positions =
      flatten({{1, 0, 10}, {0.7f, 1, 7}, {0.7f, -1, 7}, {0.7f, 1, 7.003f}, {0.7f, -1, 7.003f}});
  const std::vector<std::int32_t> triangles{0, 1, 2, 0, 3, 4, 0, 4, 1};
  VertexVisibility visibility(triangles, 5, {0, 1, 2});
  visibility.update(positions);
  EXPECT_TRUE(is_visible(visibility, 0));
}

// Refit: moving the blocker aside and back changes the answer each time.
TEST(VertexVisibility, UpdateFollowsMovedPositions) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(5.0f));
  EXPECT_FALSE(is_visible(visibility, Scene::kPoint));
  visibility.update(Scene::positions(5.0f, 10.0f));
  EXPECT_TRUE(is_visible(visibility, Scene::kPoint));
  visibility.update(Scene::positions(5.0f));
  EXPECT_FALSE(is_visible(visibility, Scene::kPoint));
}

TEST(VertexVisibility, AnswersInQueryOrder) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(5.0f));
  // Vertex 3 is a blocker corner, seen directly; vertex 0 is behind the blocker.
  EXPECT_EQ(visibility.visible({3, 0, 3}), (std::vector<std::uint8_t>{1, 0, 1}));
}

TEST(VertexVisibility, QueryBeforeUpdateIsAUsageError) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  EXPECT_EQ(test::capture_error([&] { visibility.visible({0}); }).kind(), ErrorKind::kUsage);
}

TEST(VertexVisibility, VertexOutOfRangeIsAUsageError) {
  const Scene scene;
  VertexVisibility visibility(scene.triangles, Scene::kVertexCount, {0, 1});
  visibility.update(Scene::positions(5.0f));
  EXPECT_EQ(test::capture_error([&] { visibility.visible({Scene::kVertexCount}); }).kind(), ErrorKind::kUsage);
}

TEST(VertexVisibility, OccluderIdOutOfRangeIsAUsageError) {
  const Scene scene;
  const Error error = test::capture_error([&] {
    VertexVisibility(scene.triangles, Scene::kVertexCount, {0, 2});
  });
  EXPECT_EQ(error.kind(), ErrorKind::kUsage);
}

// Camera space: a ground quad (vertices 0–3, triangles 0 and 1) in the plane z = 10 facing the camera, spanning
// x, y ∈ [−10, 10], and a small occluding quad (vertices 4–7, triangles 2 and 3) at z = 8 over x, y ∈ [−1, 1].
// Points on the ground lie on triangle 0 (corners 0, 1, 2: where y < x).
struct ShadowScene {
  std::vector<std::int32_t> triangles{0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  static constexpr int kVertexCount = 8;
  std::vector<float> positions = flatten({{-10, -10, 10}, {10, -10, 10}, {10, 10, 10}, {-10, 10, 10},
                                          {-1, -1, 8},    {1, -1, 8},    {1, 1, 8},    {-1, 1, 8}});
  std::vector<std::int32_t> ground_corners{0, 1, 2};
};

float key_visibility_at(const ShadowScene& scene, const std::array<float, 3>& point,
                        const std::array<float, 3>& direction) {
  VertexVisibility visibility(scene.triangles, ShadowScene::kVertexCount, {0, 1, 2, 3});
  visibility.update(scene.positions);
  return visibility.key_visibility({point[0], point[1], point[2]}, scene.ground_corners, direction).at(0);
}

// The key toward the camera (−z): the quad stands between it and the point.
TEST(KeyVisibility, APointUnderAnOccluderTowardTheKeyIsShadowed) {
  EXPECT_EQ(key_visibility_at(ShadowScene{}, {0.2f, 0.1f, 10.0f}, {0.0f, 0.0f, -1.0f}), 0.0f);
}

TEST(KeyVisibility, APointBesideTheOccluderIsLit) {
  EXPECT_EQ(key_visibility_at(ShadowScene{}, {5.0f, 2.0f, 10.0f}, {0.0f, 0.0f, -1.0f}), 1.0f);
}

// A key from the side moves the shadow: the point beside the quad is under it along (−1.5, 0, −1).
TEST(KeyVisibility, AKeyFromTheSideShadowsAPointBesideTheOccluder) {
  const float length = std::sqrt(1.5f * 1.5f + 1.0f);
  EXPECT_EQ(key_visibility_at(ShadowScene{}, {3.0f, 0.0f, 10.0f}, {-1.5f / length, 0.0f, -1.0f / length}), 0.0f);
}

// Surface samples as a visibility buffer holds them (triangle 0's (b1, b2) of the points under and beside the quad,
// and a pixel on no triangle between them): interpolated as the shading interpolates, the empty pixel lit.
TEST(KeyVisibility, SurfaceSamplesAreShadowedWhereTheirPointsAreAndAnEmptyPixelIsLit) {
  const ShadowScene scene;
  VertexVisibility visibility(scene.triangles, ShadowScene::kVertexCount, {0, 1, 2, 3});
  visibility.update(scene.positions);
  EXPECT_EQ(visibility.key_visibility(scene.positions, scene.triangles, {0, -1, 0}, {0.005f, 0.505f, 0, 0, 0.15f, 0.6f},
                                      {0.0f, 0.0f, -1.0f}),
            (std::vector<float>{0.0f, 1.0f, 1.0f}));
}

// A point on a tilted plane, its key grazing the plane at 1e-3 rad: the ray starts on the point's triangle and
// runs along its neighbours, which float error would otherwise hit.
TEST(KeyVisibility, APointOnAPlaneIsNotShadowedByItsOwnTrianglesAtAGrazingKey) {
  // The plane through (0, 0, 10) with unit normal n (toward the camera) and in-plane unit vectors u, v; a fan of
  // four triangles around vertex 0.
  const std::array<double, 3> n0{0.3, -0.2, -1.0};
  const double nl = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
  const std::array<double, 3> n{n0[0] / nl, n0[1] / nl, n0[2] / nl};
  const double ul = std::sqrt(n[2] * n[2] + n[0] * n[0]);
  const std::array<double, 3> u{n[2] / ul, 0.0, -n[0] / ul};  // n × (0, 1, 0), normalised
  const std::array<double, 3> v{n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  auto at = [&](double a, double b) {
    return std::array<float, 3>{float(a * u[0] + b * v[0]), float(a * u[1] + b * v[1]), float(10 + a * u[2] + b * v[2])};
  };
  const std::vector<float> positions = flatten({at(0, 0), at(5, 0), at(0, 5), at(-5, 0), at(0, -5)});
  const std::vector<std::int32_t> triangles{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
  VertexVisibility visibility(triangles, 5, {0, 1, 2, 3});
  visibility.update(positions);
  // A point inside triangle 0, the key grazing across the fan toward −u (over triangles 1 and 2).
  const std::array<float, 3> point = at(0.7, 0.9);
  const double tilt = 1e-3;
  const std::array<float, 3> key{float(-u[0] * std::cos(tilt) + n[0] * std::sin(tilt)),
                                 float(-u[1] * std::cos(tilt) + n[1] * std::sin(tilt)),
                                 float(-u[2] * std::cos(tilt) + n[2] * std::sin(tilt))};
  EXPECT_EQ(visibility.key_visibility({point[0], point[1], point[2]}, {0, 1, 2}, key), std::vector<float>{1.0f});
}

TEST(VisibleByNormal, SeesVerticesWhoseNormalFacesTheCamera) {
  const std::vector<float> positions{0.0f, 0.0f, 10.0f, 3.0f, 0.0f, 10.0f};
  // Vertex 0 faces the camera; vertex 1's normal points away from it (its view ray is (3, 0, 10)).
  const std::vector<float> normals{0.0f, 0.0f, -1.0f, 1.0f, 0.0f, 0.0f};
  EXPECT_EQ(visible_by_normal(positions, normals, {0, 1}), (std::vector<std::uint8_t>{1, 0}));
}

// A rig of six single-triangle faces: two opaque regions, one translucent card, lashes, and a face
// outside every region.
Rig rig_with_regions() {
  Rig rig;
  rig.vertex_count = 3;
  rig.face_count = 6;
  for (int f = 0; f <= rig.face_count; ++f) rig.first_triangle.push_back(f);
  for (int f = 0; f < rig.face_count; ++f) rig.triangles.insert(rig.triangles.end(), {0, 1, 2});
  rig.regions["face"] = RigRegion{0, 2, 0, 1, {}};
  rig.regions["eye_occlusion"] = RigRegion{0, 2, 2, 2, {}};
  rig.regions["teeth"] = RigRegion{0, 2, 3, 3, {}};
  rig.regions["eyelashes"] = RigRegion{0, 2, 4, 4, {}};
  return rig;
}

TEST(OpaqueTriangles, LeaveOutTheTranslucentRegions) {
  EXPECT_EQ(opaque_triangles(rig_with_regions()), (std::vector<std::int32_t>{0, 1, 3, 5}));
}

TEST(OpaqueTriangles, RegionBeyondTheFacesIsAValidationError) {
  Rig rig = rig_with_regions();
  rig.regions["eyelashes"].last_face = 6;
  const Error error = test::capture_error([&] { opaque_triangles(rig); });
  EXPECT_EQ(error.kind(), ErrorKind::kValidation);
  EXPECT_EQ(error.key_name(), "regions.eyelashes.faces");
}

}  // namespace
}  // namespace facelab
