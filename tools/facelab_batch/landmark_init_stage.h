// The init stage of `facelab_batch landmarks --init`: each actor's tracked landmarks to a first solution
// (facelab.solution/1) by the Ceres landmark init, the start of the photometric solve and of review renders.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "facelab/landmarks_file.h"
#include "facelab/shot.h"

#include "facelab/landmark_init.h"

namespace facelab {
struct LandmarkDetectorInfo;
struct Rig;
}

namespace facelab::cli {

struct InitSummary {
  int ok = 0, no_face = 0, failed = 0;  // (actor, frame) pairs
  double mean_error_px = 0;             // over the ok pairs, of each frame's RMS landmark error
};

// Where a detector's points sit on the rig: `embedding` when given, else the embedding `rig calibrate-landmarks`
// cached for (rig, plugin, model), else, for ibug68, the rig's ibug68 vertices with the jaw as contour slots;
// Error(kValidation) naming the rig and the calibrating command when none applies.
LandmarkCorrespondence choose_correspondence(const Rig& rig, const LandmarkDetectorInfo& detector,
                                             const std::string& model_id,
                                             const std::optional<std::filesystem::path>& embedding);

// The actor's landmarks on each frame of the file; a frame where it has no face gets an empty observation.
std::vector<LandmarkObservation> observations_of(const LandmarkFile& landmarks, const std::string& actor);

class LandmarkInitStage {
 public:
  // Loads every actor's rig, its known identity (ActorSpec::identity naming a solution), and the landmark
  // correspondence for the detector's layout: `embedding` (facelab.landmark_embedding/1) when given, else
  // the embedding `rig calibrate-landmarks` cached for (rig, plugin, model), else, for ibug68, the rig's
  // ibug68 vertices with the jaw as contour slots. Done before any frame is read, so that a rig without
  // a correspondence fails at once: Error(kValidation) naming the rig and the command that calibrates it.
  LandmarkInitStage(const Shot& shot, const LandmarkDetectorInfo& detector, const std::string& model_id,
                    const std::optional<std::filesystem::path>& embedding);
  ~LandmarkInitStage();

  // Solves every actor over the frames of `landmarks` (faces labelled by assign_tracks; a frame where the
  // actor has none is no_face), logging every `progress` frames, and writes `solution_file`.
  InitSummary run(const LandmarkFile& landmarks, const std::filesystem::path& solution_file, int progress);

 private:
  struct Actor;
  const Shot& shot_;
  std::vector<std::unique_ptr<Actor>> actors_;
};

}  // namespace facelab::cli
