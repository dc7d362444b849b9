// Tracks on two-actor synthetic shots, detected by the mediapipe478 plugin through the plugin host: both
// actors are found on every frame and never swapped (against the ground truth's head positions), a black
// frame in the sequence is a missing frame for both while the run goes on, and actors who cross keep their
// identities.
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

// A two-actor shot, its landmarks per frame (a black image in place of `black_frame` where given) and their
// tracks from the shot's hints.
struct DetectedShot {
  Shot shot;
  Solution gt;
  LandmarkFile file;
  TrackAssignment tracks;
};

std::unique_ptr<DetectedShot> detect_shot(const std::string& name, bool cross, int black_frame) {
  compute::Context context;
  SynthOptions options;
  options.rig = test::ict_rig_path();
  options.out = test::scratch_dir() / name;
  options.frames = kFrames;
  options.width = 320;
  options.height = 240;
  options.seed = 5;
  options.actors = 2;
  options.cross = cross;
  const SynthResult result = synthesise_shot(context, options);
  auto detected = std::make_unique<DetectedShot>();
  detected->shot = read_shot(result.shot);
  detected->gt = read_solution(result.ground_truth);

  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  LandmarkDetector detector(host, "mediapipe478");
  LandmarkFile& file = detected->file;
  file.point_count = detector.info().point_count;
  file.dimensions = detector.info().dimensions;
  file.image_size = {options.width, options.height};
  Plates plates(detected->shot.plates);
  const std::vector<std::uint8_t> black(std::size_t(options.width) * options.height * 3, 0);
  for (int frame = 1; frame <= kFrames; ++frame) {
    const std::vector<std::uint8_t> plate = plates.frame_srgb8(frame);
    const RgbImageView image{options.width, options.height, std::size_t(options.width) * 3,
                             frame == black_frame ? black.data() : plate.data()};
    LandmarkFrame faces{frame, {}};
    for (const FaceBox& box : detector.detect(image)) {
      const LandmarkPrediction p = detector.predict(image, box);
      FaceLandmarks face;
      face.box = {box.x0, box.y0, box.x1, box.y1};
      face.points.assign(p.points.begin(), p.points.end());
      face.confidence.assign(p.confidence.begin(), p.confidence.end());
      faces.faces.push_back(face);
    }
    file.frames.push_back(faces);
  }
  std::vector<TrackedActor> actors;
  for (const ActorSpec& actor : detected->shot.actors) actors.push_back({actor.name, actor.hint});
  detected->tracks = assign_tracks(file, actors);
  return detected;
}

// Where the ground truth puts an actor's face on a frame: its neutral iBUG-68 landmarks' centroid, posed.
std::array<double, 2> true_centre(const DetectedShot& shot, const Rig& rig, int actor, int frame) {
  const Pose& pose = *shot.gt.actors[actor].frames[frame - 1].pose;
  Vec3 centre{0, 0, 0};
  const std::vector<int>& landmarks = rig.landmarks.at("ibug68");
  for (int v : landmarks)
    for (int c = 0; c < 3; ++c) centre[c] += rig.neutral[3 * v + c] / landmarks.size();
  return project(shot.shot.camera, pose.to_camera(centre));
}

// Each face an actor was given lies on that actor's face and nearer to it than to the other's; returns how
// many frames each actor has a face on.
std::array<int, 2> check_identities(const DetectedShot& shot) {
  const Rig rig = load_rig(test::ict_rig_path());
  std::array<int, 2> found{0, 0};
  for (const LandmarkFrame& frame : shot.file.frames)
    for (int a = 0; a < 2; ++a) {
      const FaceLandmarks* face = actor_face(frame, shot.gt.actors[a].name);
      if (!face) continue;
      ++found[a];
      const double u = 0.5 * (face->box[0] + face->box[2]), v = 0.5 * (face->box[1] + face->box[3]);
      const auto own = true_centre(shot, rig, a, frame.frame), other = true_centre(shot, rig, 1 - a, frame.frame);
      const double to_own = std::hypot(u - own[0], v - own[1]), to_other = std::hypot(u - other[0], v - other[1]);
      EXPECT_LT(to_own, 0.25 * (face->box[2] - face->box[0]))
          << shot.gt.actors[a].name << " on frame " << frame.frame << ": its box is not on its face";
      EXPECT_LT(to_own, to_other) << shot.gt.actors[a].name << " on frame " << frame.frame << ": swapped";
    }
  return found;
}

// Side by side, with a black frame; made by the first test of the process.
class TwoActorShot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!shot_) shot_ = detect_shot("two_actors", false, kBlackFrame);
  }
  static void TearDownTestSuite() { shot_.reset(); }
  static std::unique_ptr<DetectedShot> shot_;
};
std::unique_ptr<DetectedShot> TwoActorShot::shot_;

TEST_F(TwoActorShot, BothActorsAreFoundOnEveryFrameAndNeverSwapped) {
  ASSERT_EQ(shot_->tracks.actors.size(), 2u);
  const std::array<int, 2> found = check_identities(*shot_);
  EXPECT_EQ(found[0], kFrames - 1) << "every frame but the black one";
  EXPECT_EQ(found[1], kFrames - 1) << "every frame but the black one";
}

TEST_F(TwoActorShot, BlackFrameIsAMissingFrameForEveryActorAndTheTracksGoOn) {
  for (const ActorTrack& actor : shot_->tracks.actors) {
    EXPECT_EQ(actor.missing_frames, std::vector<int>{kBlackFrame}) << actor.name;
    EXPECT_EQ(actor.frames.size(), std::size_t(kFrames - 1)) << actor.name;
    EXPECT_EQ(actor.tracks.size(), 1u) << actor.name << ": the drop-out should be bridged";
  }
}

// The actors swap sides; the farther one passes behind the nearer and is hidden for a few frames.
TEST(CrossingActors, KeepTheirIdentitiesThroughTheOcclusion) {
  const std::unique_ptr<DetectedShot> shot = detect_shot("crossing", true, 0);
  const std::array<int, 2> found = check_identities(*shot);
  EXPECT_EQ(found[0], kFrames) << "the nearer actor is never hidden";
  EXPECT_GE(found[1], kFrames - 4) << "the farther actor is hidden only while the nearer passes";
}

}  // namespace
}  // namespace facelab
