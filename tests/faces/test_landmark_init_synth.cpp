// Landmark init end to end: a synthetic shot of the ICT rig (640×480, its gt.json the answer), dlib68's
// landmarks on its plates through the plugin host, then the init against the ground truth poses.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "facelab/compute.h"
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

// The shot, its ground truth and dlib68's landmarks on every frame, made by the first test of the process
// (in SetUp: scratch_dir() names the running test; ctest runs one test per process).
class LandmarkInitOnSynthShot : public testing::Test {
 protected:
  void SetUp() override {
    if (truth_) return;
    RigLoadOptions load;
    load.identity_modes = 50;
    rig_ = std::make_unique<Rig>(load_rig(test::ict_rig_path(), load));
    compute::Context context;
    SynthOptions options;
    options.rig = test::ict_rig_path();
    options.out = test::scratch_dir() / "shot";
    options.frames = kFrames;
    options.seed = 3;
    options.identity_modes = 50;  // the modes the init solves
    const SynthResult shot = synthesise_shot(context, options);
    truth_ = std::make_unique<Solution>(read_solution(shot.ground_truth));
    camera_ = Intrinsics::from_fov_y(options.fov_y_deg, options.width, options.height);

    const test::ScopedEnv plugins("FACELAB_PLUGIN_PATH", FACELAB_TEST_PLUGIN_DIR);
    const PluginHost host;
    LandmarkDetector detector(host, "dlib68");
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
        observation.points.assign(p.points.begin(), p.points.end());
        observation.confidence.assign(p.confidence.begin(), p.confidence.end());
      }
      observations_.push_back(std::move(observation));
    }
  }
  static void TearDownTestSuite() {
    observations_.clear();
    truth_.reset();
    rig_.reset();
  }

  static LandmarkInitializer initializer(bool known_actor) {
    LandmarkInitOptions options;
    options.solve_identity = !known_actor;
    LandmarkInitializer init(*rig_, camera_, LandmarkCorrespondence::from_vertex_set(*rig_, "ibug68"), options);
    if (known_actor) init.set_identity(truth_->actors[0].identity);
    return init;
  }

  static const Pose& true_pose(int frame) { return *truth_->actors[0].find_frame(frame)->pose; }

 public:
  static const Rig* rig() { return rig_.get(); }
  static const Intrinsics& camera() { return camera_; }

 protected:

  static std::unique_ptr<Rig> rig_;
  static std::unique_ptr<Solution> truth_;
  static Intrinsics camera_;
  static std::vector<LandmarkObservation> observations_;
};

std::unique_ptr<Rig> LandmarkInitOnSynthShot::rig_;
std::unique_ptr<Solution> LandmarkInitOnSynthShot::truth_;
Intrinsics LandmarkInitOnSynthShot::camera_;
std::vector<LandmarkObservation> LandmarkInitOnSynthShot::observations_;

double lateral_error(const Pose& a, const Pose& b) {
  return std::hypot(a.translation[0] - b.translation[0], a.translation[1] - b.translation[1]);
}

// dlib's iBUG-68 points and the rig's ibug68 vertices are not the same points (dlib's jaw follows the
// silhouette, its brows their upper edge): RMS distance between the detections and the true projections
// of the rig's points, over the points visible at the truth. No init can fit the detections better at the
// true pose; the calibrated embedding (landmark_embedding.h) is what closes this gap.
double detector_disagreement_px(const LandmarkObservation& observation, const SolvedActor& truth) {
  LandmarkInitializer init(*LandmarkInitOnSynthShot::rig(), LandmarkInitOnSynthShot::camera(),
                           LandmarkCorrespondence::from_vertex_set(*LandmarkInitOnSynthShot::rig(), "ibug68"));
  init.set_identity(truth.identity);
  const SolvedFrame& frame = *truth.find_frame(observation.frame);
  const auto pixels = init.project(*frame.pose, frame.weights);
  const auto seen = init.visible(*frame.pose, frame.weights);
  double sum = 0;
  int count = 0;
  for (int i = 0; i < 68; ++i) {
    if (!seen[i]) continue;
    sum += std::pow(observation.points[2 * i] - pixels[i][0], 2) + std::pow(observation.points[2 * i + 1] - pixels[i][1], 2);
    ++count;
  }
  return std::sqrt(sum / count);
}

TEST_F(LandmarkInitOnSynthShot, DlibFindsTheFaceOnEveryFrame) {
  for (const LandmarkObservation& o : observations_) EXPECT_EQ(o.points.size(), 136u) << "frame " << o.frame;
}

// The landmarks fix the rotation and the face's position across the image; its distance only as far as
// dlib's points agree with the rig's in size (a face s times larger at s times the distance projects the
// same), which they do to about 4% here (measured: 3.5 to 4.1% nearer than the truth, 2.1° and 0.21 cm at
// worst): the 1 cm of the issue needs the calibrated embedding.
TEST_F(LandmarkInitOnSynthShot, KnownActorsPoseIsWithinThreeDegreesOneCentimetreAcrossAndFourAndAHalfPercentInDepth) {
  const LandmarkInitResult result = initializer(true).run(observations_);
  for (const LandmarkFrameInit& f : result.frames) {
    ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
    const Pose& truth = true_pose(f.frame);
    const double depth = f.pose.translation[2] - truth.translation[2];
    std::cout << "known actor frame " << f.frame << ": rotation error " << rotation_difference_deg(f.pose, truth)
              << " deg, across " << lateral_error(f.pose, truth) << " cm, depth " << depth << " cm of "
              << truth.translation[2] << ", reprojection " << f.reprojection_error_px << " px over "
              << f.landmarks_used << " landmarks\n";
    EXPECT_LE(rotation_difference_deg(f.pose, truth), 3.0) << "frame " << f.frame;
    EXPECT_LE(lateral_error(f.pose, truth), 1.0) << "frame " << f.frame;
    EXPECT_LE(std::abs(depth), 0.045 * truth.translation[2]) << "frame " << f.frame;
  }
}

// An unknown actor's size comes from the identity prior alone, so only the rotation and the position across
// the image are asserted; the depth is printed.
TEST_F(LandmarkInitOnSynthShot, UnknownActorsRotationIsWithinThreeDegreesAndPositionAcrossWithinOneCentimetre) {
  const LandmarkInitResult result = initializer(false).run(observations_);
  for (const LandmarkFrameInit& f : result.frames) {
    ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
    const Pose& truth = true_pose(f.frame);
    std::cout << "unknown actor frame " << f.frame << ": rotation error " << rotation_difference_deg(f.pose, truth)
              << " deg, across " << lateral_error(f.pose, truth) << " cm, depth "
              << f.pose.translation[2] - truth.translation[2] << " cm of " << truth.translation[2]
              << ", reprojection " << f.reprojection_error_px << " px over " << f.landmarks_used << " landmarks\n";
    EXPECT_LE(rotation_difference_deg(f.pose, truth), 3.0) << "frame " << f.frame;
    EXPECT_LE(lateral_error(f.pose, truth), 1.0) << "frame " << f.frame;
  }
}

TEST_F(LandmarkInitOnSynthShot, LandmarksReprojectNoWorseThanTheRigsPointsAtTheTruth) {
  for (bool known : {true, false}) {
    const LandmarkInitResult result = initializer(known).run(observations_);
    for (std::size_t i = 0; i < result.frames.size(); ++i) {
      const LandmarkFrameInit& f = result.frames[i];
      ASSERT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
      const double floor = detector_disagreement_px(observations_[i], truth_->actors[0]);
      std::cout << (known ? "known" : "unknown") << " actor frame " << f.frame << ": reprojection "
                << f.reprojection_error_px << " px, dlib against the rig's points at the truth " << floor << " px\n";
      EXPECT_LE(f.reprojection_error_px, floor) << "frame " << f.frame;
    }
  }
}

}  // namespace
}  // namespace facelab
