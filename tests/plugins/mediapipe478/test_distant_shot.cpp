// A synthetic shot seen from farther away: its 640×480 frames shrunk to 0.6 and placed in an empty 1920×1080
// plate, so that the face is about 100 px tall (a mid-long shot), with the camera and the hint box moved
// with them. The faces are found frame after frame (FaceFinder: tracking mode, regions, whole frame) and
// linked into the shot's one actor; the landmark init then solves every frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "facelab/compute.h"
#include "facelab/landmark_init.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/shot.h"
#include "facelab/synth.h"
#include "facelab/tracks.h"
#include "group_plate.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr int kFrames = 4;
constexpr int kWidth = 1920, kHeight = 1080;
constexpr double kScale = 0.6;      // 640×480 → 384×288
constexpr int kLeft = 1210, kTop = 590;  // where the shrunk frame goes: off centre, near a corner

struct DistantShot {
  Shot shot;  // the synthetic one, with the camera and the hint moved into the larger plate
  std::vector<test::RgbPlate> frames;
};

// The shot, each frame defocused by a Gaussian of `blur_sigma` plate pixels once placed.
std::unique_ptr<DistantShot> make_shot(float blur_sigma = 0) {
  compute::Context context;
  SynthOptions options;
  options.rig = test::ict_rig_path();
  options.out = test::scratch_dir() / "shot";
  options.frames = kFrames;
  options.seed = 3;
  const SynthResult result = synthesise_shot(context, options);
  auto distant = std::make_unique<DistantShot>();
  distant->shot = read_shot(result.shot);
  Plates plates(distant->shot.plates);
  for (int frame = 1; frame <= kFrames; ++frame)
    distant->frames.push_back(test::placed_smaller({plates.width(), plates.height(), plates.frame_srgb8(frame)},
                                                   kScale, kLeft, kTop, kWidth, kHeight, blur_sigma));
  Intrinsics& camera = distant->shot.camera;
  camera = {kScale * camera.fx, kScale * camera.fy, kScale * camera.cx + kLeft, kScale * camera.cy + kTop,
            kWidth, kHeight, std::nullopt};
  for (ActorSpec& actor : distant->shot.actors)
    if (actor.hint)
      for (int c = 0; c < 4; ++c) actor.hint->box[c] = kScale * actor.hint->box[c] + (c % 2 ? kTop : kLeft);
  return distant;
}

// The shot's frames through FaceFinder with `plugin`, and the faces linked into the shot's actors (with
// their hint boxes, or, `without_hints`, as a plate without a shot would be).
LandmarkFile find_faces(const DistantShot& shot, const std::string& plugin, TrackAssignment* tracks,
                        bool without_hints = false, int* full_searches = nullptr) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  LandmarkDetector detector(host, plugin);
  std::vector<TrackedActor> actors;
  for (const ActorSpec& actor : shot.shot.actors)
    actors.push_back({actor.name, without_hints ? std::nullopt : actor.hint});
  FaceFinder finder(detector, actors);
  LandmarkFile file;
  file.point_count = detector.info().point_count;
  file.dimensions = detector.info().dimensions;
  file.image_size = {kWidth, kHeight};
  for (int frame = 1; frame <= kFrames; ++frame) {
    const test::RgbPlate& plate = shot.frames[frame - 1];
    file.frames.push_back(
        {frame, finder.find(frame, {plate.width, plate.height, std::size_t(plate.width) * 3, plate.rgb.data()})});
  }
  std::printf("%s: whole-frame searches %d, region searches %d over %d frames\n", plugin.c_str(),
              finder.full_searches(), finder.region_searches(), kFrames);
  if (full_searches) *full_searches = finder.full_searches();
  *tracks = assign_tracks(file, actors);
  return file;
}

// Found on every frame, as the one actor, and followed: the whole frame is searched on the first frame only.
void expect_one_actor_on_every_frame(const DistantShot& shot, bool without_hints) {
  TrackAssignment tracks;
  int full_searches = 0;
  const LandmarkFile file = find_faces(shot, "mediapipe478", &tracks, without_hints, &full_searches);
  EXPECT_EQ(full_searches, 1);
  ASSERT_EQ(tracks.actors.size(), 1u);
  EXPECT_EQ(tracks.actors[0].frames.size(), std::size_t(kFrames));
  EXPECT_EQ(tracks.actors[0].tracks.size(), 1u);
  EXPECT_EQ(tracks.unassigned_faces, 0);
  for (const LandmarkFrame& frame : file.frames) {
    ASSERT_EQ(frame.faces.size(), 1u) << "frame " << frame.frame;
    const auto& b = frame.faces[0].box;
    std::printf("frame %d: box %.0f x %.0f px at (%.0f, %.0f)\n", frame.frame, b[2] - b[0], b[3] - b[1], b[0], b[1]);
    EXPECT_GT(b[0], kLeft) << "frame " << frame.frame;
    EXPECT_LT(b[2], kLeft + kScale * 640) << "frame " << frame.frame;
    EXPECT_GT(b[3] - b[1], 70) << "frame " << frame.frame;
  }
}

// From its hint box first, and from the whole frame alone (the search at every scale).
TEST(ADistantShot, Mediapipe478FindsTheFaceOnEveryFrameAsTheShotsOneActorWithOrWithoutItsHint) {
  const std::unique_ptr<DistantShot> shot = make_shot();
  expect_one_actor_on_every_frame(*shot, false);
  expect_one_actor_on_every_frame(*shot, true);
}

// Defocus of σ = 3 px at 1080p (a 110 px face): detection and tracking mode hold.
TEST(ADistantShot, DefocusedBy3PxTheFaceIsStillFoundOnEveryFrameAsOneActor) {
  expect_one_actor_on_every_frame(*make_shot(3), true);
}

TEST(ADistantShot, Dlib68LandmarkInitSolvesEveryFrame) {
  const std::unique_ptr<DistantShot> shot = make_shot();
  TrackAssignment tracks;
  const LandmarkFile file = find_faces(*shot, "dlib68", &tracks);
  ASSERT_EQ(tracks.actors.size(), 1u);
  ASSERT_EQ(tracks.actors[0].frames.size(), std::size_t(kFrames));
  std::vector<LandmarkObservation> observations;
  for (const LandmarkFrame& frame : file.frames) {
    LandmarkObservation observation;
    observation.frame = frame.frame;
    if (const FaceLandmarks* face = actor_face(frame, tracks.actors[0].name)) {
      observation.points.assign(face->points.begin(), face->points.end());
      observation.confidence.assign(face->confidence.begin(), face->confidence.end());
    }
    observations.push_back(observation);
  }
  RigLoadOptions load;
  load.identity_modes = 50;
  const Rig rig = load_rig(test::ict_rig_path(), load);
  LandmarkInitializer init(rig, shot->shot.camera, LandmarkCorrespondence::from_vertex_set(rig, "ibug68", "jaw"));
  const LandmarkInitResult result = init.run(observations);
  ASSERT_EQ(result.frames.size(), std::size_t(kFrames));
  for (const LandmarkFrameInit& f : result.frames) {
    std::printf("frame %d: reprojection RMS %.2f px over %d landmarks\n", f.frame, f.reprojection_error_px,
                f.landmarks_used);
    EXPECT_EQ(f.status, FrameStatus::kOk) << "frame " << f.frame;
  }
}

}  // namespace
}  // namespace facelab
