// Tracks on a two-actor synthetic shot, detected by the mediapipe478 plugin through the plugin host: both
// actors are found on every frame and never swapped (against the ground truth's head positions), and a
// black frame in the sequence is a missing frame for both while the run goes on.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "facelab/compute.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "facelab/synth.h"
#include "facelab/tracks.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr int kFrames = 12;
constexpr int kBlackFrame = 6;

// The shot, its landmarks per frame (frame kBlackFrame replaced by a black image) and their tracks; made by
// the first test of the process.
class TwoActorShot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (tracks_) return;
    compute::Context context;
    SynthOptions options;
    options.rig = test::ict_rig_path();
    options.out = test::scratch_dir() / "two_actors";
    options.frames = kFrames;
    options.width = 320;
    options.height = 240;
    options.seed = 5;
    options.actors = 2;
    const SynthResult result = synthesise_shot(context, options);
    shot_ = std::make_unique<Shot>(read_shot(result.shot));
    gt_ = std::make_unique<Solution>(read_solution(result.ground_truth));

    const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
    LandmarkDetector detector(host, "mediapipe478");
    file_ = std::make_unique<LandmarkFile>();
    file_->point_count = detector.info().point_count;
    file_->dimensions = detector.info().dimensions;
    file_->image_size = {options.width, options.height};
    Plates plates(shot_->plates);
    const std::vector<std::uint8_t> black(std::size_t(options.width) * options.height * 3, 0);
    for (int frame = 1; frame <= kFrames; ++frame) {
      const std::vector<std::uint8_t> plate = plates.frame_srgb8(frame);
      const RgbImageView image{options.width, options.height, std::size_t(options.width) * 3,
                               frame == kBlackFrame ? black.data() : plate.data()};
      LandmarkFrame detected{frame, {}};
      for (const FaceBox& box : detector.detect(image)) {
        const LandmarkPrediction p = detector.predict(image, box);
        FaceLandmarks face;
        face.box = {box.x0, box.y0, box.x1, box.y1};
        face.points.assign(p.points.begin(), p.points.end());
        face.confidence.assign(p.confidence.begin(), p.confidence.end());
        detected.faces.push_back(face);
      }
      file_->frames.push_back(detected);
    }
    std::vector<TrackedActor> actors;
    for (const ActorSpec& actor : shot_->actors) actors.push_back({actor.name, actor.hint});
    tracks_ = std::make_unique<TrackAssignment>(assign_tracks(*file_, actors));
  }
  static void TearDownTestSuite() {
    tracks_.reset();
    file_.reset();
    gt_.reset();
    shot_.reset();
  }

  // Where the ground truth puts an actor's face on a frame: its neutral iBUG-68 landmarks' centroid, posed.
  static std::array<double, 2> true_centre(const Rig& rig, int actor, int frame) {
    const Pose& pose = *gt_->actors[actor].frames[frame - 1].pose;
    Vec3 centre{0, 0, 0};
    const std::vector<int>& landmarks = rig.landmarks.at("ibug68");
    for (int v : landmarks)
      for (int c = 0; c < 3; ++c) centre[c] += rig.neutral[3 * v + c] / landmarks.size();
    return project(shot_->camera, pose.to_camera(centre));
  }

  static std::unique_ptr<Shot> shot_;
  static std::unique_ptr<Solution> gt_;
  static std::unique_ptr<LandmarkFile> file_;
  static std::unique_ptr<TrackAssignment> tracks_;
};

std::unique_ptr<Shot> TwoActorShot::shot_;
std::unique_ptr<Solution> TwoActorShot::gt_;
std::unique_ptr<LandmarkFile> TwoActorShot::file_;
std::unique_ptr<TrackAssignment> TwoActorShot::tracks_;

TEST_F(TwoActorShot, BothActorsAreFoundOnEveryFrameAndNeverSwapped) {
  const Rig rig = load_rig(test::ict_rig_path());
  ASSERT_EQ(tracks_->actors.size(), 2u);
  for (const LandmarkFrame& frame : file_->frames) {
    if (frame.frame == kBlackFrame) continue;
    for (int a = 0; a < 2; ++a) {
      const FaceLandmarks* face = actor_face(frame, gt_->actors[a].name);
      ASSERT_TRUE(face) << gt_->actors[a].name << " on frame " << frame.frame;
      const double u = 0.5 * (face->box[0] + face->box[2]), v = 0.5 * (face->box[1] + face->box[3]);
      const auto own = true_centre(rig, a, frame.frame), other = true_centre(rig, 1 - a, frame.frame);
      const double to_own = std::hypot(u - own[0], v - own[1]), to_other = std::hypot(u - other[0], v - other[1]);
      EXPECT_LT(to_own, 0.25 * (face->box[2] - face->box[0]))
          << gt_->actors[a].name << " on frame " << frame.frame << ": its box is not on its face";
      EXPECT_LT(to_own, to_other) << gt_->actors[a].name << " on frame " << frame.frame << ": swapped";
    }
  }
}

TEST_F(TwoActorShot, BlackFrameIsAMissingFrameForEveryActorAndTheTracksGoOn) {
  for (const ActorTrack& actor : tracks_->actors) {
    EXPECT_EQ(actor.missing_frames, std::vector<int>{kBlackFrame}) << actor.name;
    EXPECT_EQ(actor.frames.size(), std::size_t(kFrames - 1)) << actor.name;
    EXPECT_EQ(actor.tracks.size(), 1u) << actor.name << ": the drop-out should be bridged";
  }
}

}  // namespace
}  // namespace facelab
