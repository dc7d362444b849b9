// Faces across frames and actors (DESIGN.md §2): links the per-frame detections of a landmarks file into one
// track per actor over the shot, so that each actor solves independently and identities never swap.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "facelab/landmarks_file.h"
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

// The face of `actor` on `frame`, nullptr when it has none there.
const FaceLandmarks* actor_face(const LandmarkFrame& frame, const std::string& actor);

}  // namespace facelab
