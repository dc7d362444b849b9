// Tracks on hand-made detections: faces that cross, vanish, appear from nowhere for one frame, or are named
// by a hint on a middle frame keep their identities.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "facelab/tracks.h"
#include "support/test_support.h"

namespace facelab {
namespace {

// A face of `size` px centred at (cx, cy) with five points whose layout depends on `person`, as two people's
// landmarks differ: the eyes, nose and mouth corners at person-specific spacings.
FaceLandmarks face_at(double cx, double cy, double size, int person) {
  FaceLandmarks face;
  face.box = {cx - size / 2, cy - size / 2, cx + size / 2, cy + size / 2};
  const double eyes = (0.18 + 0.08 * person) * size, mouth = (0.12 + 0.06 * person) * size;
  face.points = {cx - eyes, cy - 0.15 * size, cx + eyes, cy - 0.15 * size, cx, cy + 0.05 * size,
                 cx - mouth, cy + 0.25 * size, cx + mouth, cy + 0.25 * size};
  face.confidence.assign(5, 1.0);
  return face;
}

LandmarkFile detections(int frames, const std::function<std::vector<FaceLandmarks>(int)>& faces_of_frame) {
  LandmarkFile file;
  file.layout = "five";
  file.point_count = 5;
  file.dimensions = 2;
  file.image_size = {640, 480};
  for (int frame = 1; frame <= frames; ++frame) file.frames.push_back({frame, faces_of_frame(frame)});
  return file;
}

double centre_x(const FaceLandmarks& face) { return 0.5 * (face.box[0] + face.box[2]); }

// Person 0 walks left to right, person 1 right to left, at another depth (a smaller face): they cross at
// frame 16, where both boxes overlap.
std::vector<FaceLandmarks> crossing(int frame) {
  return {face_at(100 + 14.0 * (frame - 1), 200, 80, 0), face_at(520 - 14.0 * (frame - 1), 210, 64, 1)};
}

TEST(Tracks, CrossingFacesKeepTheirActors) {
  LandmarkFile file = detections(30, crossing);
  const TrackAssignment result = assign_tracks(file, {{"walker", std::nullopt}, {"runner", std::nullopt}});
  for (const LandmarkFrame& frame : file.frames) {
    const FaceLandmarks* walker = actor_face(frame, "walker");
    const FaceLandmarks* runner = actor_face(frame, "runner");
    ASSERT_TRUE(walker && runner) << "frame " << frame.frame;
    EXPECT_NEAR(centre_x(*walker), 100 + 14.0 * (frame.frame - 1), 1e-9) << "frame " << frame.frame;
    EXPECT_NEAR(centre_x(*runner), 520 - 14.0 * (frame.frame - 1), 1e-9) << "frame " << frame.frame;
  }
  EXPECT_EQ(result.actors[0].tracks.size(), 1u);
  EXPECT_EQ(result.actors[1].tracks.size(), 1u);
}

TEST(Tracks, HiddenFaceDuringACrossingIsBridgedNotSwapped) {
  // The far face is hidden behind the near one for frames 14-18: one detection there, the near one's.
  LandmarkFile file = detections(30, [](int frame) {
    std::vector<FaceLandmarks> faces = crossing(frame);
    if (frame >= 14 && frame <= 18) faces.pop_back();
    return faces;
  });
  const TrackAssignment result = assign_tracks(file, {{"walker", std::nullopt}, {"runner", std::nullopt}});
  EXPECT_EQ(result.actors[0].missing_frames, std::vector<int>{});
  EXPECT_EQ(result.actors[1].missing_frames, (std::vector<int>{14, 15, 16, 17, 18}));
  for (const LandmarkFrame& frame : file.frames) {
    EXPECT_NEAR(centre_x(*actor_face(frame, "walker")), 100 + 14.0 * (frame.frame - 1), 1e-9) << "frame " << frame.frame;
    if (const FaceLandmarks* runner = actor_face(frame, "runner")) {
      EXPECT_NEAR(centre_x(*runner), 520 - 14.0 * (frame.frame - 1), 1e-9) << "frame " << frame.frame;
    }
  }
  EXPECT_EQ(result.actors[1].tracks.size(), 1u) << "the prediction should carry the hidden face across";
}

TEST(Tracks, FaceVanishingForFiveFramesReturnsToItsActor) {
  // Two neighbours whose boxes touch; the right one leaves for frames 10-14 while drifting right.
  LandmarkFile file = detections(24, [](int frame) {
    std::vector<FaceLandmarks> faces{face_at(200, 240, 100, 0)};
    if (frame < 10 || frame > 14) faces.push_back(face_at(290 + 2.0 * frame, 240, 100, 1));
    return faces;
  });
  const TrackAssignment result = assign_tracks(file, {{"left", std::nullopt}, {"right", std::nullopt}});
  EXPECT_EQ(result.actors[0].missing_frames, std::vector<int>{});
  EXPECT_EQ(result.actors[1].missing_frames, (std::vector<int>{10, 11, 12, 13, 14}));
  for (const LandmarkFrame& frame : file.frames) {
    EXPECT_DOUBLE_EQ(centre_x(*actor_face(frame, "left")), 200) << "frame " << frame.frame;
    if (const FaceLandmarks* right = actor_face(frame, "right")) {
      EXPECT_DOUBLE_EQ(centre_x(*right), 290 + 2.0 * frame.frame) << "frame " << frame.frame;
    }
  }
  EXPECT_EQ(result.actors[1].tracks.size(), 1u);
}

TEST(Tracks, FaceGoneLongerThanTheBridgeRejoinsItsActorAsANewTrack) {
  TrackOptions options;
  options.max_missing = 4;
  LandmarkFile file = detections(30, [](int frame) {
    std::vector<FaceLandmarks> faces{face_at(150, 240, 100, 0)};
    if (frame < 8 || frame > 20) faces.push_back(face_at(450, 240, 90, 1));
    return faces;
  });
  const TrackAssignment result = assign_tracks(file, {{"left", std::nullopt}, {"right", std::nullopt}}, options);
  EXPECT_EQ(result.actors[1].tracks.size(), 2u);
  EXPECT_EQ(result.actors[1].frames.size(), 30u - 13u);
  EXPECT_EQ(result.unassigned_faces, 0);
  for (const LandmarkFrame& frame : file.frames)
    if (const FaceLandmarks* right = actor_face(frame, "right")) {
      EXPECT_DOUBLE_EQ(centre_x(*right), 450) << "frame " << frame.frame;
    }
}

TEST(Tracks, OneFrameFalsePositiveJoinsNoActor) {
  LandmarkFile file = detections(12, [](int frame) {
    std::vector<FaceLandmarks> faces{face_at(150, 240, 100, 0), face_at(450, 240, 90, 1)};
    if (frame == 7) faces.push_back(face_at(300, 100, 40, 2));
    return faces;
  });
  const TrackAssignment result = assign_tracks_left_to_right(file);
  ASSERT_EQ(result.actors.size(), 2u) << "a one-frame detection is not a third person";
  EXPECT_EQ(result.unassigned_faces, 1);
  const FaceLandmarks& stray = file.frames[6].faces[2];
  EXPECT_FALSE(stray.actor.has_value());
  for (const ActorTrack& actor : result.actors) EXPECT_TRUE(actor.missing_frames.empty()) << actor.name;
}

TEST(Tracks, HintOnAMiddleFrameSeedsItsActorForwardsAndBackwards) {
  // Listed right face first: without the hints, left-to-right order would name them the other way.
  LandmarkFile file = detections(30, [](int frame) {
    return std::vector<FaceLandmarks>{face_at(150 + 3.0 * frame, 240, 100, 0), face_at(450 - 3.0 * frame, 250, 90, 1)};
  });
  const std::vector<TrackedActor> actors{{"alice", ActorHint{15, {345, 200, 435, 290}}},
                                         {"bob", ActorHint{15, {150, 190, 240, 290}}}};
  const TrackAssignment result = assign_tracks(file, actors);
  for (const LandmarkFrame& frame : file.frames) {
    ASSERT_TRUE(actor_face(frame, "alice") && actor_face(frame, "bob")) << "frame " << frame.frame;
    EXPECT_DOUBLE_EQ(centre_x(*actor_face(frame, "alice")), 450 - 3.0 * frame.frame) << "frame " << frame.frame;
    EXPECT_DOUBLE_EQ(centre_x(*actor_face(frame, "bob")), 150 + 3.0 * frame.frame) << "frame " << frame.frame;
  }
}

TEST(Tracks, HintOverNoFaceLeavesItsActorTheFaceOthersDidNotTake) {
  LandmarkFile file = detections(10, [](int) {
    return std::vector<FaceLandmarks>{face_at(150, 240, 100, 0), face_at(450, 250, 90, 1)};
  });
  const std::vector<TrackedActor> actors{{"stray", ActorHint{4, {0, 0, 60, 60}}},
                                         {"right", ActorHint{4, {400, 200, 500, 300}}}};
  const TrackAssignment result = assign_tracks(file, actors);
  for (const LandmarkFrame& frame : file.frames) {
    ASSERT_TRUE(actor_face(frame, "stray") && actor_face(frame, "right")) << "frame " << frame.frame;
    EXPECT_DOUBLE_EQ(centre_x(*actor_face(frame, "stray")), 150) << "frame " << frame.frame;
    EXPECT_DOUBLE_EQ(centre_x(*actor_face(frame, "right")), 450) << "frame " << frame.frame;
  }
}

TEST(Tracks, ActorsWithoutHintsAreOrderedLeftToRightOnTheFirstFrameWhereAllAreSeen) {
  // Only the right face is there on frames 1-4; the left one enters on frame 5.
  LandmarkFile file = detections(12, [](int frame) {
    std::vector<FaceLandmarks> faces{face_at(500, 240, 100, 1)};
    if (frame >= 5) faces.push_back(face_at(120, 240, 100, 0));
    return faces;
  });
  const TrackAssignment result = assign_tracks(file, {{"first", std::nullopt}, {"second", std::nullopt}});
  EXPECT_EQ(result.actors[0].frames, (std::vector<int>{5, 6, 7, 8, 9, 10, 11, 12}));
  EXPECT_EQ(result.actors[0].missing_frames, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(result.actors[1].frames.size(), 12u);
  EXPECT_DOUBLE_EQ(centre_x(*actor_face(file.frames[0], "second")), 500);
  EXPECT_DOUBLE_EQ(centre_x(*actor_face(file.frames[8], "first")), 120);
}

TEST(Tracks, PlateActorsAreNamedFaceOneTwoFromLeftToRight) {
  LandmarkFile file = detections(6, [](int) {
    return std::vector<FaceLandmarks>{face_at(500, 240, 100, 1), face_at(120, 240, 100, 0)};
  });
  const TrackAssignment result = assign_tracks_left_to_right(file);
  ASSERT_EQ(result.actors.size(), 2u);
  EXPECT_EQ(result.actors[0].name, "face1");
  EXPECT_EQ(result.actors[1].name, "face2");
  EXPECT_DOUBLE_EQ(centre_x(*actor_face(file.frames[3], "face1")), 120);
  EXPECT_DOUBLE_EQ(centre_x(*actor_face(file.frames[3], "face2")), 500);
}

TEST(Tracks, EveryFaceGetsItsTrackIdAndFramesWithoutAFaceAreReported) {
  LandmarkFile file = detections(5, [](int frame) {
    return frame == 3 ? std::vector<FaceLandmarks>{} : std::vector<FaceLandmarks>{face_at(300, 240, 120, 0)};
  });
  const TrackAssignment result = assign_tracks(file, {{"actor1", std::nullopt}});
  EXPECT_EQ(result.actors[0].missing_frames, std::vector<int>{3});
  EXPECT_EQ(result.actors[0].frames, (std::vector<int>{1, 2, 4, 5}));
  for (const LandmarkFrame& frame : file.frames)
    for (const FaceLandmarks& face : frame.faces) {
      EXPECT_EQ(face.actor, std::optional<std::string>("actor1"));
      EXPECT_EQ(face.track, result.actors[0].tracks.front());
    }
}

TEST(Tracks, ActorNamedTwiceIsAUsageError) {
  LandmarkFile file = detections(2, [](int) { return std::vector<FaceLandmarks>{face_at(300, 240, 120, 0)}; });
  const Error error = test::capture_error([&] { assign_tracks(file, {{"a", std::nullopt}, {"a", std::nullopt}}); });
  EXPECT_EQ(error.kind(), ErrorKind::kUsage);
  EXPECT_NE(error.message().find("'a'"), std::string::npos) << error.what();
}

}  // namespace
}  // namespace facelab
