// facelab.landmark_embedding/1 on the ICT rig: round trips, refusals that name the file and key, surface
// points that follow the mesh, and the jaw contour rule of the ICT README.
#include "facelab/landmark_embedding.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>

#include "facelab/error.h"
#include "facelab/json.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

constexpr double kPi = 3.14159265358979323846;

class LandmarkEmbeddingFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RigLoadOptions options;
    options.identity_modes = 0;
    rig_ = new Rig(load_rig(test::ict_rig_path(), options));
  }
  static void TearDownTestSuite() { delete rig_; }

  // Two surface points, a jaw contour point and one resting on a surface anchor.
  static LandmarkEmbedding four_points() {
    LandmarkEmbedding e;
    e.layout = "test3";
    e.topology_hash = rig_->topology_hash;
    e.plugin = "test_plugin";
    e.model_id = "model 1";
    e.renders = 7;
    EmbeddedPoint a, b, c, d;
    a.triangle = 10;
    a.barycentrics = {0.25f, 0.5f};
    b.triangle = rig_->triangle_count() - 1;
    b.barycentrics = {0.1f, 0.0f};
    c.kind = EmbeddedPoint::Kind::kContour;
    c.contour = "jaw";
    c.index = 3;
    d = c;
    d.index = 15;
    d.triangle = 20;
    d.barycentrics = {0.5f, 0.5f};
    e.points = {a, b, c, d};
    e.fit_error_px = {0.5f, 1.25f, 3.0f, 2.5f};
    return e;
  }

  // `four_points` written, then `edit` applied to its JSON text.
  static fs::path edited_file(const std::function<void(json::Value&)>& edit) {
    const fs::path path = test::scratch_dir() / "embedding.json";
    write_landmark_embedding(path, four_points());
    json::Value doc = json::parse_file(path);
    edit(doc);
    std::ofstream(path) << json::dump(doc);
    return path;
  }

  static Rig* rig_;
};
Rig* LandmarkEmbeddingFile::rig_ = nullptr;

TEST_F(LandmarkEmbeddingFile, RoundTripsEveryPointKind) {
  const fs::path path = test::scratch_dir() / "embedding.json";
  const LandmarkEmbedding written = four_points();
  write_landmark_embedding(path, written);
  const LandmarkEmbedding read = read_landmark_embedding(path, *rig_);
  EXPECT_EQ(read.layout, "test3");
  EXPECT_EQ(read.topology_hash, rig_->topology_hash);
  EXPECT_EQ(read.plugin, "test_plugin");
  EXPECT_EQ(read.model_id, "model 1");
  EXPECT_EQ(read.renders, 7);
  ASSERT_EQ(read.points.size(), 4u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(read.points[i].kind, EmbeddedPoint::Kind::kSurface);
    EXPECT_EQ(read.points[i].triangle, written.points[i].triangle);
    EXPECT_EQ(read.points[i].barycentrics, written.points[i].barycentrics);
  }
  EXPECT_EQ(read.points[2].kind, EmbeddedPoint::Kind::kContour);
  EXPECT_EQ(read.points[2].contour, "jaw");
  EXPECT_EQ(read.points[2].index, 3);
  EXPECT_EQ(read.points[2].triangle, -1);
  EXPECT_EQ(read.points[3].kind, EmbeddedPoint::Kind::kContour);
  EXPECT_EQ(read.points[3].index, 15);
  EXPECT_EQ(read.points[3].triangle, 20);
  EXPECT_EQ(read.points[3].barycentrics, written.points[3].barycentrics);
  EXPECT_EQ(read.fit_error_px, written.fit_error_px);
}

TEST_F(LandmarkEmbeddingFile, RefusesAnotherTopologyNamingTheFile) {
  const fs::path path = edited_file([](json::Value& doc) { doc["topology_hash"] = "0123456789abcdef"; });
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "topology_hash");
  EXPECT_NE(std::string(e.what()).find("0123456789abcdef"), std::string::npos) << e.what();
}

TEST_F(LandmarkEmbeddingFile, RefusesATriangleTheRigLacks) {
  const fs::path path = edited_file([](json::Value& doc) { doc["points"][1]["triangle"] = rig_->triangle_count(); });
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "points[1].triangle");
}

TEST_F(LandmarkEmbeddingFile, RefusesBarycentricsOutsideTheTriangle) {
  const fs::path path = edited_file([](json::Value& doc) { doc["points"][0]["barycentrics"] = {0.7, 0.6}; });
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "points[0].barycentrics");
}

TEST_F(LandmarkEmbeddingFile, RefusesAContourTheRigLacks) {
  const fs::path path = edited_file([](json::Value& doc) { doc["points"][2]["contour"] = "lips"; });
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "points[2].contour");
}

TEST_F(LandmarkEmbeddingFile, RefusesAMissingPointList) {
  const fs::path path = edited_file([](json::Value& doc) { doc.erase("points"); });
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "points");
}

TEST_F(LandmarkEmbeddingFile, RefusesAnotherFormat) {
  const fs::path path = edited_file([](json::Value& doc) { doc["format"] = "facelab.landmarks/1"; });
  EXPECT_EQ(test::capture_error([&] { read_landmark_embedding(path, *rig_); }).kind(), ErrorKind::kFormat);
}

TEST_F(LandmarkEmbeddingFile, VertexListEvaluatesToItsVertices) {
  const std::vector<int>& ibug = rig_->landmarks.at("ibug68");
  const LandmarkEmbedding e = embedding_from_vertices(*rig_, "ibug68", ibug);
  const std::vector<float> points = evaluate_embedding(e, *rig_, rig_->neutral, Pose{});
  ASSERT_EQ(points.size(), 3 * ibug.size());
  for (std::size_t i = 0; i < ibug.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(points[3 * i + c], rig_->neutral[3 * ibug[i] + c]) << "point " << i;
}

TEST_F(LandmarkEmbeddingFile, SurfacePointMovesWithItsTriangle) {
  const LandmarkEmbedding e = four_points();
  std::vector<float> moved = rig_->neutral;
  for (float& x : moved) x += 1.5f;
  const std::vector<float> rest = evaluate_embedding(e, *rig_, rig_->neutral, Pose{});
  const std::vector<float> shifted = evaluate_embedding(e, *rig_, moved, Pose{});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(shifted[c] - rest[c], 1.5f, 1e-5f);
}

// four_points with refits of its first surface point at yaw -30 and +30 (the second keeps its own).
LandmarkEmbedding with_turned_points(LandmarkEmbedding e, int left_triangle, int right_triangle) {
  for (const auto& [yaw, triangle] : {std::pair{-30.0, left_triangle}, std::pair{30.0, right_triangle}}) {
    YawPoints turned;
    turned.yaw_deg = yaw;
    turned.points.resize(e.points.size());
    turned.points[0].triangle = triangle;
    turned.points[0].barycentrics = {0.5f, 0.25f};
    e.by_yaw.push_back(turned);
  }
  return e;
}

// A pose at distance 80 straight ahead, turned by yaw about the camera's vertical.
Pose turned_pose(double yaw_deg) {
  Pose pose;
  pose.rotation = {0, yaw_deg * kPi / 180, 0};
  pose.translation = {0, 0, 80};
  return pose;
}

TEST_F(LandmarkEmbeddingFile, RoundTripsTurnedHeadPoints) {
  const fs::path path = test::scratch_dir() / "embedding.json";
  const LandmarkEmbedding written = with_turned_points(four_points(), 30, 40);
  write_landmark_embedding(path, written);
  const LandmarkEmbedding read = read_landmark_embedding(path, *rig_);
  ASSERT_EQ(read.by_yaw.size(), 2u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(read.by_yaw[j].yaw_deg, written.by_yaw[j].yaw_deg);
    ASSERT_EQ(read.by_yaw[j].points.size(), 4u);
    EXPECT_EQ(read.by_yaw[j].points[0].triangle, written.by_yaw[j].points[0].triangle);
    EXPECT_EQ(read.by_yaw[j].points[0].barycentrics, written.by_yaw[j].points[0].barycentrics);
    EXPECT_EQ(read.by_yaw[j].points[1].triangle, -1);
  }
}

TEST_F(LandmarkEmbeddingFile, RefusesTurnedHeadYawsThatDoNotIncrease) {
  const fs::path path = test::scratch_dir() / "embedding.json";
  write_landmark_embedding(path, with_turned_points(four_points(), 30, 40));
  json::Value doc = json::parse_file(path);
  doc["by_yaw"][1]["yaw_deg"] = -30.0;
  std::ofstream(path) << json::dump(doc);
  const Error e = test::capture_error([&] { read_landmark_embedding(path, *rig_); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "by_yaw[1].yaw_deg");
}

TEST(ViewYaw, IsZeroFacingTheCameraAndFollowsTheTurn) {
  EXPECT_NEAR(view_yaw_deg(turned_pose(0)), 0.0, 1e-9);
  EXPECT_NEAR(view_yaw_deg(turned_pose(60)), 60.0, 1e-9);
  EXPECT_NEAR(view_yaw_deg(turned_pose(-25)), -25.0, 1e-9);
}

// A head off to the side but turned to look into the lens faces the camera.
TEST(ViewYaw, CountsTheTurnFromTheDirectionOfTheCamera) {
  Pose pose = turned_pose(0);
  pose.translation = {80, 0, 80};
  pose.rotation = {0, -45 * kPi / 180, 0};
  EXPECT_NEAR(view_yaw_deg(pose), -90.0, 1e-9);
  pose.rotation = {0, 45 * kPi / 180, 0};
  EXPECT_NEAR(view_yaw_deg(pose), 0.0, 1e-9);
}

TEST(YawBlend, InterpolatesBetweenNeighboursAndClampsBeyondTheEnds) {
  const std::vector<double> yaws = {-40, -20, 0, 20, 40};
  const YawBlend mid = yaw_blend(yaws, 25);
  EXPECT_EQ(mid.first, 3);
  EXPECT_EQ(mid.second, 4);
  EXPECT_NEAR(mid.t, 0.25, 1e-12);
  const YawBlend beyond = yaw_blend(yaws, 70);
  EXPECT_EQ(beyond.first, 4);
  EXPECT_EQ(beyond.second, 4);
  EXPECT_EQ(yaw_blend(yaws, -90).first, 0);
}

TEST_F(LandmarkEmbeddingFile, TurnedHeadPointsBlendWithTheViewYaw) {
  const LandmarkEmbedding plain = four_points();
  const LandmarkEmbedding e = with_turned_points(plain, 30, 40);
  LandmarkEmbedding left = plain, right = plain;
  left.points[0] = e.by_yaw[0].points[0];
  right.points[0] = e.by_yaw[1].points[0];
  const Pose pose = turned_pose(15);  // three quarters of the way from -30 to +30
  const auto blended = evaluate_embedding(e, *rig_, rig_->neutral, pose);
  const auto a = evaluate_embedding(left, *rig_, rig_->neutral, pose);
  const auto b = evaluate_embedding(right, *rig_, rig_->neutral, pose);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(blended[c], 0.25 * a[c] + 0.75 * b[c], 1e-4) << c;
  const auto own = evaluate_embedding(plain, *rig_, rig_->neutral, pose);
  for (int c = 3; c < 6; ++c) EXPECT_EQ(blended[c], own[c]) << "the second point keeps its own";
}

TEST_F(LandmarkEmbeddingFile, EvaluationRefusesAnotherTopology) {
  LandmarkEmbedding e = four_points();
  e.topology_hash = "0123456789abcdef";
  EXPECT_EQ(test::capture_error([&] { evaluate_embedding(e, *rig_, rig_->neutral, Pose{}); }).kind(),
            ErrorKind::kValidation);
}

// The README's worked example: jaw landmark 0 on the neutral marches to jaw_forward[0][7] at 20° yaw and
// [21] at 40° when its side is turned away, and stays on the landmark when turned toward the camera. The
// README's picks hold for a distant (near-orthographic) camera; at 60 cm perspective moves the silhouette.
class JawContour : public LandmarkEmbeddingFile {
 protected:
  static int pick(double yaw_deg) {
    EmbeddedPoint point;
    point.kind = EmbeddedPoint::Kind::kContour;
    point.contour = "jaw";
    point.index = 0;
    Pose pose;
    pose.rotation = {0, yaw_deg * kPi / 180, 0};  // positive: the face turns toward the image's left
    pose.translation = {0, 0, 6000};
    return contour_vertex(*rig_, point, rig_->neutral, pose);
  }
};

TEST_F(JawContour, AwaySideMarchesForwardToTheSilhouette) {
  EXPECT_EQ(pick(20), rig_->contours.at("jaw_forward")[0][7]);
  EXPECT_EQ(pick(40), rig_->contours.at("jaw_forward")[0][21]);
}

TEST_F(JawContour, SideTowardTheCameraKeepsTheLandmark) {
  EXPECT_EQ(pick(-20), rig_->contours.at("jaw")[0][0]);
}

TEST_F(JawContour, ChinMarchesAlongTheUndersideWhenRaised) {
  EmbeddedPoint point;
  point.kind = EmbeddedPoint::Kind::kContour;
  point.contour = "jaw";
  point.index = 8;
  Pose raised;
  raised.rotation = {-20 * kPi / 180, 0, 0};  // chin up: the top of the head tilts away from the camera
  raised.translation = {0, 0, 60};
  const std::vector<int>& underside = rig_->contours.at("jaw")[8];
  const int v = contour_vertex(*rig_, point, rig_->neutral, raised);
  EXPECT_NE(std::find(underside.begin(), underside.end(), v), underside.end());
  EXPECT_NE(v, underside[0]);
}

TEST_F(JawContour, AnchoredPointRestsOnItsAnchorFacingTheCameraAndMarchesTurnedAway) {
  LandmarkEmbedding e;
  e.layout = "test1";
  e.topology_hash = rig_->topology_hash;
  EmbeddedPoint point;
  point.kind = EmbeddedPoint::Kind::kContour;
  point.contour = "jaw";
  point.index = 0;
  point.triangle = 10;
  point.barycentrics = {0.25f, 0.25f};
  e.points = {point};
  EmbeddedPoint surface = point;
  surface.kind = EmbeddedPoint::Kind::kSurface;
  LandmarkEmbedding anchor_only = e;
  anchor_only.points = {surface};
  Pose toward, away;
  toward.rotation = {0, -20 * kPi / 180, 0};
  away.rotation = {0, 20 * kPi / 180, 0};
  toward.translation = away.translation = {0, 0, 60};
  EXPECT_EQ(evaluate_embedding(e, *rig_, rig_->neutral, toward),
            evaluate_embedding(anchor_only, *rig_, rig_->neutral, toward));
  const int v = contour_vertex(*rig_, point, rig_->neutral, away);
  const std::vector<float> marched = evaluate_embedding(e, *rig_, rig_->neutral, away);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(marched[c], rig_->neutral[3 * v + c]);
}

TEST_F(JawContour, RefusesAnIndexTheRigLacks) {
  EmbeddedPoint point;
  point.kind = EmbeddedPoint::Kind::kContour;
  point.contour = "jaw";
  point.index = 17;
  EXPECT_EQ(test::capture_error([&] { contour_vertex(*rig_, point, rig_->neutral, Pose{}); }).kind(),
            ErrorKind::kValidation);
}

TEST(LandmarkGroups, CoverIbug68Once) {
  std::vector<int> seen(68, 0);
  for (const auto& [name, ids] : landmark_groups("ibug68"))
    for (int i : ids) ++seen.at(i);
  for (int i = 0; i < 68; ++i) EXPECT_EQ(seen[i], 1) << "point " << i;
}

TEST(LandmarkGroups, KeepMediapipeGroupsApartAndInRange) {
  const auto groups = landmark_groups("mediapipe478");
  EXPECT_EQ(groups.size(), 6u);
  std::vector<int> seen(478, 0);
  for (const auto& [name, ids] : groups)
    for (int i : ids) ++seen.at(i);
  for (int i = 0; i < 478; ++i) EXPECT_LE(seen[i], 1) << "point " << i;
  EXPECT_EQ(groups.at("iris").size(), 10u);
}

}  // namespace
}  // namespace facelab
