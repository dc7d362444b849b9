// Calibrated landmark embeddings of the ICT rig for the dlib68 and mediapipe478 plugins, checked on held-out
// renders (other poses, expressions, identities, albedo and light than calibration's): the mean distance of
// the detections to the projected embedded points per landmark group at 640×480. It measures the detector as
// much as the embedding, so every group's figure is printed.
#include "facelab/landmark_embedding.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "facelab/compute.h"
#include "facelab/plugin_host.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr int kCalibrationRenders = 24;
constexpr int kHeldOutRenders = 12;

class LandmarkCalibration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RigLoadOptions options;
    options.identity_modes = 50;
    rig_ = new Rig(load_rig(test::ict_rig_path(), options));
    context_ = new compute::Context();
    host_ = new PluginHost({FACELAB_TEST_PLUGIN_DIR});
  }
  static void TearDownTestSuite() {
    delete host_;
    delete context_;
    delete rig_;
  }

  static CalibrationOptions calibration() {
    CalibrationOptions options;
    options.views.count = kCalibrationRenders;
    options.views.seed = 1;
    return options;
  }
  static CalibrationViews held_out() {
    CalibrationViews views;
    views.count = kHeldOutRenders;
    views.seed = 2;
    return views;
  }

  static void print(const std::string& what, const EmbeddingAccuracy& accuracy) {
    std::printf("%s over %d held-out renders (mean px at 640x480):", what.c_str(), accuracy.renders);
    for (const auto& [group, px] : accuracy.group_mean_px)
      std::printf("  %s %.2f (median %.2f)", group.c_str(), px, accuracy.group_median_px.at(group));
    std::printf("\n");
  }

  static Rig* rig_;
  static compute::Context* context_;
  static PluginHost* host_;
};
Rig* LandmarkCalibration::rig_ = nullptr;
compute::Context* LandmarkCalibration::context_ = nullptr;
PluginHost* LandmarkCalibration::host_ = nullptr;

// Bounds per group, in px at 640×480: 2 where the detector allows it, else a little above the figure measured
// (PoCL CPU; the renders and detectors are deterministic), which the test that asserts it names.
void expect_within(const EmbeddingAccuracy& accuracy, const std::map<std::string, double>& bounds) {
  for (const auto& [group, bound] : bounds) {
    ASSERT_TRUE(accuracy.group_mean_px.count(group)) << group;
    EXPECT_LE(accuracy.group_mean_px.at(group), bound) << group;
  }
}

TEST_F(LandmarkCalibration, Dlib68EmbeddingMatchesHeldOutDetections) {
  LandmarkDetector detector(*host_, "dlib68");
  const LandmarkEmbedding embedding = calibrate_landmark_embedding(*context_, *rig_, detector, calibration());
  EXPECT_EQ(embedding.layout, "ibug68");
  EXPECT_EQ(embedding.topology_hash, rig_->topology_hash);
  const EmbeddingAccuracy accuracy = measure_embedding(*context_, *rig_, detector, embedding, held_out());
  print("dlib68 calibrated", accuracy);
  EXPECT_GE(accuracy.renders, kHeldOutRenders / 2);
  // Measured: jaw 9.05, brows 4.61, eyes 8.10, nose 2.58, mouth 3.17 (medians 7.51, 3.51, 5.30, 2.22, 2.67).
  // dlib's HOG + 68-point model misreads these renders: on closed or upturned eyes it puts the eye contour
  // 10-20 px too high, onto the brows, and its jawline wanders by ~10 px (the in-sample fit of the jaw points
  // is no better), so 2 px is out of reach for this detector whatever the embedding.
  expect_within(accuracy, {{"jaw", 11}, {"brows", 5.5}, {"eyes", 9}, {"nose", 3}, {"mouth", 4}});
}

TEST_F(LandmarkCalibration, Dlib68EmbeddingBeatsTheRigVertexList) {
  LandmarkDetector detector(*host_, "dlib68");
  const LandmarkEmbedding calibrated = calibrate_landmark_embedding(*context_, *rig_, detector, calibration());
  const LandmarkEmbedding vertices = embedding_from_vertices(*rig_, "ibug68", rig_->landmarks.at("ibug68"));
  const EmbeddingAccuracy with_calibration = measure_embedding(*context_, *rig_, detector, calibrated, held_out());
  const EmbeddingAccuracy with_vertices = measure_embedding(*context_, *rig_, detector, vertices, held_out());
  print("dlib68 calibrated", with_calibration);
  print("dlib68 rig.json ibug68 vertices", with_vertices);
  EXPECT_LT(with_calibration.group_mean_px.at("all"), with_vertices.group_mean_px.at("all"));
  EXPECT_LT(with_calibration.group_mean_px.at("jaw"), with_vertices.group_mean_px.at("jaw"));
}

TEST_F(LandmarkCalibration, Mediapipe478EmbeddingMatchesHeldOutDetections) {
  LandmarkDetector detector(*host_, "mediapipe478");
  const LandmarkEmbedding embedding = calibrate_landmark_embedding(*context_, *rig_, detector, calibration());
  EXPECT_EQ(embedding.layout, "mediapipe478");
  ASSERT_EQ(embedding.points.size(), 478u);
  const EmbeddingAccuracy accuracy = measure_embedding(*context_, *rig_, detector, embedding, held_out());
  print("mediapipe478 calibrated", accuracy);
  EXPECT_GE(accuracy.renders, kHeldOutRenders / 2);
  // Measured: eyes 1.58, iris 1.61, mouth 1.46, nose 1.89, brows 2.39, jaw (the face oval) 4.40 (before the
  // per-yaw refits: 1.73, 1.61, 1.42, 1.96, 2.37, 4.85). 48 or 96 calibration renders gave the same, and
  // `rig calibrate-landmarks` (200, 50 held out) eyes 1.56, iris 1.44, mouth 1.53, nose 2.04, brows 2.41,
  // jaw 4.52 before the refits: the rest is the detector's scatter on these renders (the
  // oval's forehead and cheek points have no edge to hold them on a bald head); no jaw contour fits the oval
  // better than a surface point. The nose sits at the 2 px edge, so its bound leaves room.
  expect_within(accuracy, {{"eyes", 2}, {"iris", 2}, {"mouth", 2}, {"nose", 2.25}, {"brows", 2.75}, {"jaw", 5.5}});
}

}  // namespace
}  // namespace facelab
