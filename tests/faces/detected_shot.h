// The fixture of the tests that run the landmark init on real detections: a synthetic shot of the ICT rig
// (640×480, 4 frames, gt.json its answer) with its plates in display sRGB, a detector's landmarks on them, an
// embedding calibrated in the test, and the init's errors against the ground truth.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "facelab/compute.h"
#include "facelab/landmark_embedding.h"
#include "facelab/landmark_init.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/solution.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab::test {

class DetectedShot : public testing::Test {
 protected:
  static constexpr int kFrames = 4;

  // Renders the shot with the head turned by yaw_deg ± yaw_range_deg (seed 3, 50 identity modes: those the
  // init solves). Call from SetUp: scratch_dir() names the running test, and ctest runs one test per process.
  void render(double yaw_deg, double yaw_range_deg) {
    yaw_deg_ = yaw_deg;
    RigLoadOptions load;
    load.identity_modes = 50;
    rig_ = std::make_unique<Rig>(load_rig(ict_rig_path(), load));
    SynthOptions options;
    options.rig = ict_rig_path();
    options.out = scratch_dir() / "shot";
    options.frames = kFrames;
    options.seed = 3;
    options.yaw_deg = yaw_deg;
    options.yaw_range_deg = yaw_range_deg;
    options.identity_modes = 50;
    const SynthResult shot = synthesise_shot(context_, options);
    truth_ = std::make_unique<Solution>(read_solution(shot.ground_truth));
    camera_ = Intrinsics::from_fov_y(options.fov_y_deg, options.width, options.height);
    PlateSource source;
    source.path = shot.plates;
    Plates plates(source);
    width_ = plates.width();
    height_ = plates.height();
    for (int frame = 1; frame <= kFrames; ++frame) frames_.push_back(plates.frame_srgb8(frame));
  }

  // The detector's best face and its (u, v) points on every frame; no points where it found no face.
  std::vector<LandmarkObservation> detect(LandmarkDetector& detector) const {
    std::vector<LandmarkObservation> observations;
    for (int frame = 1; frame <= kFrames; ++frame) {
      const RgbImageView image{width_, height_, static_cast<std::size_t>(width_) * 3, frames_[frame - 1].data()};
      LandmarkObservation observation;
      observation.frame = frame;
      const std::vector<FaceBox> boxes = detector.detect(image);
      if (!boxes.empty()) {
        const LandmarkPrediction p = detector.predict(image, boxes.front());
        const int dimensions = detector.info().dimensions;  // mediapipe478: (u, v, z); the init uses (u, v)
        for (std::size_t i = 0; i < p.confidence.size(); ++i)
          observation.points.insert(observation.points.end(),
                                    {p.points[dimensions * i], p.points[dimensions * i + 1]});
        observation.confidence.assign(p.confidence.begin(), p.confidence.end());
      }
      observations.push_back(std::move(observation));
    }
    return observations;
  }

  // The detector's embedding calibrated on 24 renders (other poses, identities and light than the shot's)
  // whose yaw reaches views_yaw_range_deg, and its detections on the shot.
  void calibrate_and_detect(LandmarkDetector& detector, double views_yaw_range_deg) {
    CalibrationOptions calibration;
    calibration.views.count = 24;
    calibration.views.seed = 1;
    calibration.views.yaw_range_deg = views_yaw_range_deg;
    embedding_ =
        std::make_unique<LandmarkEmbedding>(calibrate_landmark_embedding(context_, *rig_, detector, calibration));
    observations_ = detect(detector);
  }

  // The init on the embedding; a known actor is given its true identity.
  LandmarkInitializer initializer(bool known_actor) const {
    LandmarkInitOptions options;
    options.solve_identity = !known_actor;
    LandmarkInitializer init(*rig_, camera_, LandmarkCorrespondence::from_embedding(*embedding_), options);
    if (known_actor) init.set_identity(truth_->actors[0].identity);
    return init;
  }

  const SolvedFrame& truth(int frame) const { return *truth_->actors[0].find_frame(frame); }
  const Pose& true_pose(int frame) const { return *truth(frame).pose; }

  static double lateral_error(const Pose& a, const Pose& b) {
    return std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1]);
  }

  // Mean distance of the detections the init used on f's frame to the landmarks' projections at `pose` and
  // `weights` (at the init's identity).
  double mean_reprojection_px(const LandmarkInitializer& init, const LandmarkFrameInit& f, const Pose& pose,
                              const std::vector<double>& weights) const {
    const LandmarkObservation& observation = observations_[f.frame - 1];
    const auto pixels = init.project(pose, weights);
    double sum = 0;
    for (int i : f.used)
      sum += std::hypot(observation.points[2 * i] - pixels[i][0], observation.points[2 * i + 1] - pixels[i][1]);
    return sum / f.used.size();
  }
  double mean_reprojection_px(const LandmarkInitializer& init, const LandmarkFrameInit& f) const {
    return mean_reprojection_px(init, f, f.pose, f.weights);
  }

  void print(const char* actor, const LandmarkInitializer& init, const LandmarkFrameInit& f) const {
    const Pose& truth = true_pose(f.frame);
    std::printf("%s at %.0f deg, frame %d: rotation error %.3f deg, across %.3f cm, depth %+.3f cm of %.1f, "
                "reprojection mean %.3f px (RMS %.3f) over %d landmarks\n",
                actor, yaw_deg_, f.frame, rotation_difference_deg(f.pose, truth), lateral_error(f.pose, truth),
                f.pose.translation[2] - truth.translation[2], truth.translation[2], mean_reprojection_px(init, f),
                f.reprojection_error_px, f.landmarks_used);
  }

  // What the init must reach on every frame against the ground truth. An unknown actor's size trades against
  // its distance (a face s times larger at s times the distance projects the same), so its position is
  // bounded across the view only.
  struct Bounds {
    double rotation_deg = 3.0;
    double across_cm = 1.0;
    double position_cm = 1.0;  // the distance to the true position, for a known actor
    double reprojection_px = 1.5;
  };

  // Runs the init (a known actor given its identity) on the detections and checks every frame.
  void expect_init_within(bool known_actor, const Bounds& bounds) const {
    LandmarkInitializer init = initializer(known_actor);
    const LandmarkInitResult result = init.run(observations_);
    for (const LandmarkFrameInit& f : result.frames) {
      ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
      print(known_actor ? "known actor" : "unknown actor", init, f);
      const Pose& truth = true_pose(f.frame);
      EXPECT_LE(rotation_difference_deg(f.pose, truth), bounds.rotation_deg) << "frame " << f.frame;
      EXPECT_LE(lateral_error(f.pose, truth), bounds.across_cm) << "frame " << f.frame;
      if (known_actor) {
        EXPECT_LE(std::hypot(lateral_error(f.pose, truth), f.pose.translation[2] - truth.translation[2]),
                  bounds.position_cm)
            << "frame " << f.frame;
      }
      EXPECT_LE(mean_reprojection_px(init, f), bounds.reprojection_px) << "frame " << f.frame;
    }
  }

  compute::Context context_;
  PluginHost host_{{FACELAB_TEST_PLUGIN_DIR}};
  double yaw_deg_ = 0;
  std::unique_ptr<Rig> rig_;
  std::unique_ptr<Solution> truth_;
  Intrinsics camera_;
  int width_ = 0, height_ = 0;
  std::vector<std::vector<std::uint8_t>> frames_;
  std::unique_ptr<LandmarkEmbedding> embedding_;
  std::vector<LandmarkObservation> observations_;
};

}  // namespace facelab::test
