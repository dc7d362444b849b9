// The accuracy scorer (bench/score) on constructed cases: a tiny rig built here, a truth, and solutions
// that differ from it in exactly one way.
#include <gtest/gtest.h>

#include "accuracy.h"

namespace facelab::bench {
namespace {

// A 3 × 3 grid of vertices 2 cm apart facing the camera, two expressions that move different vertices
// ("raise" lifts the middle row toward the viewer, "widen" pushes the outer columns apart) and one
// identity mode that scales the grid.
Rig grid_rig() {
  Rig rig;
  rig.name = "grid";
  rig.units = "cm";
  rig.vertex_count = 9;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) rig.neutral.insert(rig.neutral.end(), {2.0f * (col - 1), 2.0f * (1 - row), 0.0f});
  rig.expression_names = {"raise", "widen"};
  rig.expression_deltas.assign(2 * 9 * 3, 0.0f);
  for (int col = 0; col < 3; ++col) rig.expression_deltas[(3 + col) * 3 + 2] = 1.0f;
  for (int row = 0; row < 3; ++row) {
    rig.expression_deltas[9 * 3 + (row * 3) * 3] = -1.0f;
    rig.expression_deltas[9 * 3 + (row * 3 + 2) * 3] = 1.0f;
  }
  rig.identity_names = {"scale"};
  rig.identity_deltas = rig.neutral;
  for (float& d : rig.identity_deltas) d *= 0.1f;
  return rig;
}

SolvedFrame frame_at(int frame, double x_cm, std::vector<double> weights) {
  SolvedFrame f;
  f.frame = frame;
  f.pose = Pose{{0.0, 0.1, 0.0}, {x_cm, 0.0, 60.0}};
  f.weights = std::move(weights);
  return f;
}

// Four frames moving 0.5 cm a frame along x with changing weights.
Solution truth_of_grid() {
  Solution s;
  s.camera = Intrinsics::from_fov_y(30.0, 640, 480);
  SolvedActor a;
  a.name = "actor1";
  a.expressions = {"raise", "widen"};
  a.identity = {0.5};
  for (int i = 0; i < 4; ++i) a.frames.push_back(frame_at(i + 1, 0.5 * i, {0.8, 0.2 + 0.1 * i}));
  s.actors.push_back(a);
  return s;
}

const ActorScore& only_actor(const Score& s) { return s.actors.at(0); }

TEST(BenchAccuracy, TheTruthScoresZero) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  const ActorScore s = only_actor(score_solution(rig, truth, truth, "truth"));
  EXPECT_EQ(s.scored_frames, 4);
  EXPECT_DOUBLE_EQ(s.coverage, 1.0);
  EXPECT_NEAR(s.vertex_mm, 0.0, 1e-9);
  EXPECT_NEAR(s.vertex_p95_mm, 0.0, 1e-9);
  EXPECT_NEAR(s.aligned_mm, 0.0, 1e-3);
  EXPECT_NEAR(s.reprojection_px, 0.0, 1e-9);
  EXPECT_NEAR(s.rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(s.translation_mm, 0.0, 1e-9);
  EXPECT_NEAR(s.weight_mae, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.active, s.active_truth);
  EXPECT_NEAR(s.jitter_mm, s.jitter_truth_mm, 1e-9);
}

TEST(BenchAccuracy, AOneMillimetreShiftScoresOneMillimetre) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  Solution shifted = truth;
  for (SolvedFrame& f : shifted.actors[0].frames) f.pose->translation[0] += 0.1;  // cm
  const ActorScore s = only_actor(score_solution(rig, truth, shifted, "shifted"));
  EXPECT_NEAR(s.vertex_mm, 1.0, 1e-4);
  EXPECT_NEAR(s.vertex_p95_mm, 1.0, 1e-4);
  EXPECT_NEAR(s.translation_mm, 1.0, 1e-9);
  EXPECT_NEAR(s.aligned_mm, 0.0, 1e-3) << "a shift is a similarity: aligned away";
  EXPECT_GT(s.reprojection_px, 0.5);
  EXPECT_NEAR(s.weight_mae, 0.0, 1e-9);
  EXPECT_NEAR(s.jitter_mm, s.jitter_truth_mm, 1e-4) << "a constant offset adds no jitter";
}

TEST(BenchAccuracy, ASwappedWeightPairShowsInTheWeightError) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  Solution swapped = truth;
  for (SolvedFrame& f : swapped.actors[0].frames) std::swap(f.weights[0], f.weights[1]);
  const ActorScore s = only_actor(score_solution(rig, truth, swapped, "swapped"));
  // |0.8 − w| for both expressions of each frame, w = 0.2 … 0.5.
  EXPECT_NEAR(s.weight_mae, (0.6 + 0.5 + 0.4 + 0.3) / 4, 1e-6);
  EXPECT_GT(s.vertex_mm, 1.0);
}

TEST(BenchAccuracy, ExpressionsMatchByNameNotPosition) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  Solution reordered = truth;
  reordered.actors[0].expressions = {"widen", "raise"};
  for (SolvedFrame& f : reordered.actors[0].frames) std::swap(f.weights[0], f.weights[1]);
  const ActorScore s = only_actor(score_solution(rig, truth, reordered, "reordered"));
  EXPECT_NEAR(s.weight_mae, 0.0, 1e-9);
  EXPECT_NEAR(s.vertex_mm, 0.0, 1e-9);
}

TEST(BenchAccuracy, AMissingFrameLowersCoverage) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  Solution missing = truth;
  SolvedFrame& lost = missing.actors[0].frames[2];
  lost.status = FrameStatus::kNoFace;
  lost.pose.reset();
  lost.weights.clear();
  const ActorScore s = only_actor(score_solution(rig, truth, missing, "missing"));
  EXPECT_EQ(s.truth_frames, 4);
  EXPECT_EQ(s.scored_frames, 3);
  EXPECT_DOUBLE_EQ(s.coverage, 0.75);
  EXPECT_TRUE(std::isnan(s.jitter_mm)) << "no three consecutive scored frames are left";
}

TEST(BenchAccuracy, AScaleErrorIsAlignedAwayButNotInCameraSpace) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  // Without expressions the identity mode scales the grid about its centre: a similarity.
  Solution truth_still = truth;
  for (SolvedFrame& f : truth_still.actors[0].frames) f.weights = {0.0, 0.0};
  Solution scaled = truth_still;
  scaled.actors[0].identity = {1.5};  // the grid 10% larger than the truth's 5%
  const ActorScore s = only_actor(score_solution(rig, truth_still, scaled, "scaled"));
  EXPECT_GT(s.vertex_mm, 1.0);
  EXPECT_LT(s.aligned_mm, 0.3);
}

TEST(BenchAccuracy, TheNeutralFloorScoresTheExpressionsItLacks) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  const ActorScore s = only_actor(score_solution(rig, truth, neutral_at_true_pose(truth), "floor"));
  EXPECT_NEAR(s.translation_mm, 0.0, 1e-9);
  EXPECT_NEAR(s.weight_mae, (0.8 + 0.35) / 2, 1e-6);
  EXPECT_EQ(s.active, 0.0);
  EXPECT_EQ(s.active_truth, 2.0);
}

TEST(BenchAccuracy, ASolutionWithoutATruthActorIsRefused) {
  const Rig rig = grid_rig();
  const Solution truth = truth_of_grid();
  Solution other = truth;
  other.actors[0].name = "someone";
  EXPECT_THROW(score_solution(rig, truth, other, "other"), Error);
}

}  // namespace
}  // namespace facelab::bench
