// The accuracy scorer of bench/ (issue 12, docs/benchmarks.md): a solution (facelab.solution/1) against
// ground truth of the same format, in mm of face-vertex error and the other metrics, plus the floors.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "facelab/json.h"
#include "facelab/rig.h"
#include "facelab/solution.h"

namespace facelab::bench {

// A weight above this counts as active (the "mean count of active weights" metric).
constexpr double kActiveWeight = 0.05;

// One frame that both the truth and the solution have ok.
struct FrameScore {
  int frame = 0;
  double vertex_mm = 0;           // mean face-vertex distance in camera space
  double aligned_mm = 0;          // the same after the similarity that best aligns solution onto truth
  double reprojection_px = 0;     // mean face-vertex distance in the image
  double landmark_px = 0;         // mean over the rig's ibug68 vertices (NaN without that set)
  double rotation_deg = 0;
  double translation_mm = 0;
  double weight_mae = 0;          // mean |w − w_true| over the truth's expressions
  int active = 0, active_truth = 0;
};

// One actor's figures. Means are over scored frames (percentiles over every face vertex of every scored
// frame); jitter over runs of three consecutive scored frames. NaN where nothing could be scored.
struct ActorScore {
  std::string actor;
  int truth_frames = 0;           // frames the truth has ok
  int scored_frames = 0;          // of those, ok in the solution too
  double coverage = 0;            // scored / truth
  double vertex_mm = 0, vertex_p95_mm = 0;
  double aligned_mm = 0, aligned_p95_mm = 0;
  double reprojection_px = 0, landmark_px = 0;
  double rotation_deg = 0, translation_mm = 0;
  double weight_mae = 0;
  double active = 0, active_truth = 0;
  // Mean norm of the second temporal difference of face-vertex positions (mm per frame²).
  double jitter_mm = 0, jitter_truth_mm = 0;
  std::vector<FrameScore> frames;
  std::vector<double> vertex_error_mm;   // per face vertex, mean over scored frames (the heat-map)
  std::vector<double> aligned_error_mm;  // the same after the per-frame similarity alignment
};

struct Score {
  std::string label;                     // what was scored ("facelab", "peer", "floor: neutral", ...)
  std::optional<double> seconds_per_frame;
  std::vector<ActorScore> actors;
};

// Scores `solved` against `truth` on `rig` (loaded with every identity mode the truth uses). Actors match
// by name, expressions by name (an expression the solution lacks counts as weight 0); the truth's camera
// projects. Errors: an actor of the truth missing from the solution, an expression or identity the rig does
// not have, rig units other than mm, cm or m are Error(kValidation) naming the actor.
Score score_solution(const Rig& rig, const Solution& truth, const Solution& solved, const std::string& label);

// The floors (docs/benchmarks.md): solutions made from the truth that a solver should beat or reach.
Solution neutral_at_true_pose(const Solution& truth);          // weights and identity 0, the true pose
Solution mean_identity(const Solution& truth);                 // the true pose and weights, identity 0
Solution truncated_identity(const Solution& truth, int modes);  // the truth with its first `modes` modes

json::Value to_json(const Score& score, bool with_frames);

}  // namespace facelab::bench
