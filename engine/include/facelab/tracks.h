// Faces across frames and actors (DESIGN.md §2): finds each frame's faces with a landmark detector, following
// those of the frame before, and links the per-frame detections of a landmarks file into one track per actor
// over the shot, so that each actor solves independently and identities never swap.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "facelab/landmarks_file.h"
#include "facelab/plugin_host.h"
#include "facelab/shot.h"

namespace facelab {

struct TrackOptions {
  // The cost of giving a detection to a track: (1 − IoU of the detection's box with the track's predicted
  // box) + landmark_weight · (mean distance of the detection's points to the track's last points moved with
  // the prediction, over the predicted box's size). A pair above max_cost is out of gate.
  double landmark_weight = 1.0;
  double max_cost = 0.9;
  // Frames a track stays alive without a detection, its box moving on at its centre's last velocity (its
  // size kept); a face that is gone longer, or comes back outside the gate, starts a new track, which may
  // still join its actor: when its near end lies within relink_max_cost of where the actor's track across
  // the gap predicts it (centre distance in box sizes + |log of the size ratio|).
  int max_missing = 8;
  double relink_max_cost = 1.0;
  // Tracks observed on fewer frames are false positives unless a hint names them.
  int min_track_frames = 3;
  // The IoU a detection on the hint's frame needs with the hint box to seed that actor.
  double min_hint_iou = 0.3;
};

// An actor to find: its name and, when the shot gives one, its face box on one frame.
struct TrackedActor {
  std::string name;
  std::optional<ActorHint> hint;
};

struct ActorTrack {
  std::string name;
  std::vector<int> frames;          // plate frames where the actor has a face
  std::vector<int> missing_frames;  // frames of the file where it has none: the solve marks them no_face
  std::vector<int> tracks;          // the ids of the unbroken tracks linked into this actor, in time order
};

struct TrackAssignment {
  std::vector<ActorTrack> actors;   // in the order of the actors asked for
  int unassigned_faces = 0;         // detections no actor took (false positives, extra people)
};

// Links the faces of `file` into tracks and actors and writes each face's `track` (the id of its unbroken
// track, from 1) and `actor` (the actor's name, null for a face no actor took). Faces are first linked
// frame to frame (greedy by cost, so a detection goes to the track it fits best and never to another
// track while its own is in gate; constant-velocity prediction bridges drop-outs of up to max_missing
// frames); an actor then takes the track holding the detection that best overlaps its hint, or, for
// actors without a hint, the tracks seen on the first frame where that many are seen together, from left
// to right; remaining tracks join the actor they continue (no overlap in time, in gate). Error(kUsage)
// for duplicate actor names.
TrackAssignment assign_tracks(LandmarkFile& file, const std::vector<TrackedActor>& actors,
                              const TrackOptions& options = {});

// For a plate without a shot: the actors are the largest number of tracks seen together on one frame,
// named face1, face2, ... from left to right on the first frame where all of them are seen.
TrackAssignment assign_tracks_left_to_right(LandmarkFile& file, const TrackOptions& options = {});

// How FaceFinder searches a frame.
struct FaceSearchOptions {
  // A face expected on the frame (an actor's hint box on the hint's frame, a face of the frame before moved
  // on at its velocity) is searched for alone in a square of region_scale × its box's longer side around
  // it. 3.2 puts a face at 40 px of mediapipe478's 128 px input, where BlazeFace scores faces best, and
  // enlarges a small face for dlib68's HOG window from the plate rather than from the whole frame.
  double region_scale = 3.2;
  // The whole frame is searched on the first frame, on any frame where an expected face was not found or
  // fewer faces are followed than the shot has actors, and at least every full_search_every frames, for
  // faces that come in.
  int full_search_every = 30;
  // A face of the frame before is followed in tracking mode (landmarks from its previous points) and taken
  // as still there, without a detector call, when the plugin's presence is at least min_presence; a
  // plugin without presence in tracking mode (dlib68) has the face searched for in its region instead.
  double min_presence = 0.5;
  // How far a detected face may lie from where it was expected and still be predicted in tracking mode.
  double tracking_min_iou = 0.3;
};

// Finds the faces of a plate's frames, one frame after another, with one landmark detector: faces seen on the
// frame before first (their landmarks from the previous points; their region searched when the plugin loses
// them), then the actors' hint boxes on their frames, then the whole frame when something may be missing.
// A face found in a region gets its landmarks from that box; a face the tracking mode kept gets the box of
// the frame before moved and scaled as its points moved (the detector's box, not the points' bounds).
class FaceFinder {
 public:
  // `actors`: the shot's (a plate without a shot has none): their hints are searched first on their frames,
  // and while fewer faces are followed than there are actors, every frame has the whole-frame search.
  FaceFinder(LandmarkDetector& detector, std::vector<TrackedActor> actors, FaceSearchOptions options = {});

  // The faces of plate frame `frame` (frames in increasing order), left to right: box, presence (the plugin's,
  // else the detector box's score), points (NaN where the confidence is 0) and confidences.
  std::vector<FaceLandmarks> find(int frame, const RgbImageView& image);

  int full_searches() const { return full_searches_; }   // frames searched whole, so far
  int region_searches() const { return region_searches_; }

 private:
  struct Followed {
    FaceLandmarks face;
    std::array<double, 2> velocity{};  // of the box centre, pixels per frame
    bool plugin_presence = false;      // whether the presence is the plugin's own
  };
  // The landmarks of the face in `box`: in tracking mode from `before`'s points when `box` is near
  // `expected` (where `before` was expected on this frame), else from the box.
  Followed landmarks_from_box(const RgbImageView& image, const FaceBox& box, const Followed* before,
                              const std::array<double, 4>& expected);
  std::vector<FaceBox> search_around(const RgbImageView& image, const std::array<double, 4>& box);

  LandmarkDetector& detector_;
  std::vector<TrackedActor> actors_;
  FaceSearchOptions options_;
  std::vector<Followed> previous_;
  int previous_frame_ = 0;
  int last_full_search_ = std::numeric_limits<int>::min() / 2;
  int full_searches_ = 0, region_searches_ = 0;
};

// The face of `actor` on `frame`, nullptr when it has none there.
const FaceLandmarks* actor_face(const LandmarkFrame& frame, const std::string& actor);

}  // namespace facelab
