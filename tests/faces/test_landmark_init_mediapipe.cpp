// Landmark init with mediapipe478 on a synthetic shot of the ICT rig (640×480, its gt.json the answer):
// the rig's embedding for the detector calibrated in the test, the init on its eye, iris, nose, mouth and
// brow points (the face oval is left out: its calibrated points are ~5 px from the detections), against
// the ground truth poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "facelab/compute.h"
#include "facelab/landmark_embedding.h"
#include "facelab/landmark_init.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/solution.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr int kFrames = 4;

double lateral_error(const Pose& a, const Pose& b) {
  return std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1]);
}

// The shot, its ground truth, a mediapipe478 embedding calibrated on 24 renders (other poses, identities
// and light than the shot's) and the detections on every frame with the face oval's confidence zeroed.
// Made in SetUp: scratch_dir() names the running test, and ctest runs one test per process.
class MediapipeLandmarkInitOnSynthShot : public testing::Test {
 protected:
  void SetUp() override {
    RigLoadOptions load;
    load.identity_modes = 50;
    rig_ = std::make_unique<Rig>(load_rig(test::ict_rig_path(), load));
    compute::Context context;
    SynthOptions options;
    options.rig = test::ict_rig_path();
    options.out = test::scratch_dir() / "shot";
    options.frames = kFrames;
    options.seed = 3;
    options.yaw_range_deg = 15.0;
    options.identity_modes = 50;  // the modes the init solves
    const SynthResult shot = synthesise_shot(context, options);
    truth_ = std::make_unique<Solution>(read_solution(shot.ground_truth));
    camera_ = Intrinsics::from_fov_y(options.fov_y_deg, options.width, options.height);

    const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
    LandmarkDetector detector(host, "mediapipe478");
    CalibrationOptions calibration;
    calibration.views.count = 24;
    calibration.views.seed = 1;
    embedding_ =
        std::make_unique<LandmarkEmbedding>(calibrate_landmark_embedding(context, *rig_, detector, calibration));

    const std::vector<int> oval = landmark_groups("mediapipe478").at("jaw");
    PlateSource source;
    source.path = shot.plates;
    Plates plates(source);
    for (int frame = 1; frame <= kFrames; ++frame) {
      const std::vector<std::uint8_t> rgb = plates.frame_srgb8(frame);
      const RgbImageView image{plates.width(), plates.height(), static_cast<std::size_t>(plates.width()) * 3,
                               rgb.data()};
      LandmarkObservation observation;
      observation.frame = frame;
      const std::vector<FaceBox> boxes = detector.detect(image);
      if (!boxes.empty()) {
        const LandmarkPrediction p = detector.predict(image, boxes.front());
        const int dimensions = detector.info().dimensions;  // (u, v, z): the init uses (u, v)
        for (std::size_t i = 0; i < p.confidence.size(); ++i)
          observation.points.insert(observation.points.end(),
                                    {p.points[dimensions * i], p.points[dimensions * i + 1]});
        observation.confidence.assign(p.confidence.begin(), p.confidence.end());
        for (int i : oval) observation.confidence[i] = 0;
      }
      observations_.push_back(std::move(observation));
    }
  }

  LandmarkInitializer initializer(bool known_actor) const {
    LandmarkInitOptions options;
    options.solve_identity = !known_actor;
    LandmarkInitializer init(*rig_, camera_, LandmarkCorrespondence::from_embedding(*embedding_), options);
    if (known_actor) init.set_identity(truth_->actors[0].identity);
    return init;
  }

  const Pose& true_pose(int frame) const { return *truth_->actors[0].find_frame(frame)->pose; }

  // Mean distance of the used detections to the solved landmarks' projections (at the init's identity).
  double mean_reprojection_px(const LandmarkInitializer& init, const LandmarkFrameInit& f) const {
    const LandmarkObservation& observation = observations_[f.frame - 1];
    const auto pixels = init.project(f.pose, f.weights);
    double sum = 0;
    for (int i : f.used)
      sum += std::hypot(observation.points[2 * i] - pixels[i][0], observation.points[2 * i + 1] - pixels[i][1]);
    return sum / f.used.size();
  }

  void print(const char* actor, const LandmarkInitializer& init, const LandmarkFrameInit& f) const {
    const Pose& truth = true_pose(f.frame);
    std::printf("%s frame %d: rotation error %.3f deg, across %.3f cm, depth %+.3f cm of %.1f, reprojection "
                "mean %.3f px (RMS %.3f) over %d landmarks\n",
                actor, f.frame, rotation_difference_deg(f.pose, truth), lateral_error(f.pose, truth),
                f.pose.translation[2] - truth.translation[2], truth.translation[2], mean_reprojection_px(init, f),
                f.reprojection_error_px, f.landmarks_used);
  }

  std::unique_ptr<Rig> rig_;
  std::unique_ptr<Solution> truth_;
  std::unique_ptr<LandmarkEmbedding> embedding_;
  Intrinsics camera_;
  std::vector<LandmarkObservation> observations_;
};

// The targets. Measured (PoCL CPU, deterministic): rotation 0.51-0.85 deg, across 0.11-0.16 cm,
// depth -0.26..-0.40 cm of 87.4, mean reprojection 0.88-0.91 px over ~415 landmarks.
TEST_F(MediapipeLandmarkInitOnSynthShot,
       KnownActorsPoseIsWithinThreeDegreesAndOneCentimetreLandmarksWithinOneAndAHalfPixels) {
  LandmarkInitializer init = initializer(true);
  const LandmarkInitResult result = init.run(observations_);
  for (const LandmarkFrameInit& f : result.frames) {
    ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
    print("known actor", init, f);
    const Pose& truth = true_pose(f.frame);
    const double position = std::hypot(lateral_error(f.pose, truth), f.pose.translation[2] - truth.translation[2]);
    EXPECT_LE(rotation_difference_deg(f.pose, truth), 3.0) << "frame " << f.frame;
    EXPECT_LE(position, 1.0) << "frame " << f.frame;
    EXPECT_LE(mean_reprojection_px(init, f), 1.5) << "frame " << f.frame;
  }
}

// An unknown actor's size comes from the identity prior, and a face s times larger at s times the distance
// projects the same: the depth is printed, not asserted (measured -3.85..-3.99 cm of 87.4, 4.5%). Measured
// otherwise: rotation 1.20-1.51 deg, across 0.10-0.14 cm, mean reprojection 0.38-0.39 px (the identity
// absorbs part of the detector's scatter).
TEST_F(MediapipeLandmarkInitOnSynthShot,
       UnknownActorsRotationIsWithinThreeDegreesAcrossWithinOneCentimetreLandmarksWithinOneAndAHalfPixels) {
  LandmarkInitializer init = initializer(false);
  const LandmarkInitResult result = init.run(observations_);
  for (const LandmarkFrameInit& f : result.frames) {
    ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
    print("unknown actor", init, f);
    const Pose& truth = true_pose(f.frame);
    EXPECT_LE(rotation_difference_deg(f.pose, truth), 3.0) << "frame " << f.frame;
    EXPECT_LE(lateral_error(f.pose, truth), 1.0) << "frame " << f.frame;
    EXPECT_LE(mean_reprojection_px(init, f), 1.5) << "frame " << f.frame;
  }
}

}  // namespace
}  // namespace facelab
