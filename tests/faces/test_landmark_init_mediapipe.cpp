// Landmark init with mediapipe478 on a synthetic shot of the ICT rig (640×480, its gt.json the answer):
// the rig's embedding for the detector calibrated in the test, the init on its eye, iris, nose, mouth and
// brow points (the face oval is left out: its calibrated points are ~5 px from the detections), against
// the ground truth poses.
#include <gtest/gtest.h>

#include "detected_shot.h"

namespace facelab {
namespace {

// The shot near frontal (yaw within ±15°), the embedding calibrated on the default views (yaw ±40°), and the
// detections with the face oval's confidence zeroed.
class MediapipeLandmarkInitOnSynthShot : public test::DetectedShot {
 protected:
  void SetUp() override {
    render(0.0, 15.0);
    LandmarkDetector detector(host_, "mediapipe478");
    calibrate_and_detect(detector, CalibrationViews{}.yaw_range_deg);
    const std::vector<int> oval = landmark_groups("mediapipe478").at("jaw");
    for (LandmarkObservation& observation : observations_)
      if (!observation.confidence.empty())
        for (int i : oval) observation.confidence[i] = 0;
  }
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
