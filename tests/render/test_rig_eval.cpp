// Rig evaluation on the device against its twin, and the twin against double-precision geometry, on a
// small rig built here: 37 vertices (not a multiple of any block width, so block tails are exercised),
// 4 identity modes and 3 expressions.
#include <gtest/gtest.h>

#include <random>

#include "facelab/error.h"
#include "facelab/rig_eval.h"
#include "rig_comparison.h"

namespace facelab {
namespace {

using test::compare;

Rig small_rig() {
  Rig rig;
  rig.name = "small";
  rig.units = "cm";
  rig.source = "small/rig.json";
  rig.vertex_count = 37;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> position(-10.0f, 10.0f), delta(-1.0f, 1.0f);
  for (int i = 0; i < 3 * rig.vertex_count; ++i) rig.neutral.push_back(position(random));
  rig.expression_names = {"jawOpen", "browDown_L", "mouthSmile_R"};
  rig.identity_names = {"id0", "id1", "id2", "id3"};
  for (int i = 0; i < 3 * 3 * rig.vertex_count; ++i) rig.expression_deltas.push_back(delta(random));
  for (int i = 0; i < 4 * 3 * rig.vertex_count; ++i) rig.identity_deltas.push_back(delta(random));
  return rig;
}

RigCoefficients coefficients() { return {{0.25f, 0.75f, 1.0f}, {0.5f, -1.25f, 2.0f}}; }

Pose pose() {
  Pose p;
  p.rotation = {0.1, -0.3, 0.05};
  p.translation = {1.5, -2.0, 60.0};
  return p;
}

Intrinsics camera() {
  Intrinsics k = Intrinsics::from_fov_y(40.0, 640, 480);
  return k;
}

Intrinsics distorted_camera() {
  Intrinsics k = camera();
  k.distortion = Distortion{-0.2, 0.05};
  return k;
}

class RigEvaluatorShape : public ::testing::TestWithParam<RigKernelShape> {};

TEST_P(RigEvaluatorShape, MatchesTheTwin) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4, GetParam());
  evaluator.evaluate(coefficients(), pose(), camera());
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, 4, coefficients(), pose(), camera()));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

INSTANTIATE_TEST_SUITE_P(EveryBlockWidth, RigEvaluatorShape,
                         ::testing::Values(RigKernelShape{4, 0}, RigKernelShape{8, 0}, RigKernelShape{16, 0},
                                           RigKernelShape{32, 0}, RigKernelShape{64, 0}, RigKernelShape{8, 3},
                                           RigKernelShape{4, 64}, RigKernelShape{64, 4}),
                         [](const auto& info) {
                           return "Width" + std::to_string(info.param.vertices_per_item) + "Group" +
                                  std::to_string(info.param.work_group_size);
                         });

TEST(RigEvaluator, MatchesTheTwinWithRadialDistortion) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), pose(), distorted_camera());
  const auto diff =
      compare(evaluator.read(), evaluate_rig_twin(rig, 4, coefficients(), pose(), distorted_camera()));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

TEST(RigEvaluator, UsesOnlyTheFirstIdentityModes) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 2);
  const RigCoefficients c{{0.25f, 0.75f, 1.0f}, {0.5f, -1.25f}};
  evaluator.evaluate(c, pose(), camera());
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, 2, c, pose(), camera()));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

TEST(RigEvaluator, SubsetEqualsTheFullEvaluationAtThoseVertices) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), pose(), distorted_camera());
  const RigEvaluation full = evaluator.read();
  const std::vector<int> subset = {36, 0, 17, 17, 8, 35};
  evaluator.evaluate(coefficients(), pose(), distorted_camera(), subset);
  const RigEvaluation part = evaluator.read();
  ASSERT_EQ(evaluator.evaluated_count(), 6);
  for (std::size_t i = 0; i < subset.size(); ++i) {
    const int v = subset[i];
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(part.rig_positions[3 * i + c], full.rig_positions[3 * v + c]) << "vertex " << v;
      EXPECT_EQ(part.camera_positions[3 * i + c], full.camera_positions[3 * v + c]) << "vertex " << v;
    }
    for (int c = 0; c < 2; ++c) EXPECT_EQ(part.pixels[2 * i + c], full.pixels[2 * v + c]) << "vertex " << v;
  }
}

TEST(RigEvaluator, MissingTrailingCoefficientsAreZero) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate({{0.5f}, {}}, pose(), camera());
  const RigEvaluation shorter = evaluator.read();
  evaluator.evaluate({{0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f, 0.0f}}, pose(), camera());
  EXPECT_EQ(shorter.rig_positions, evaluator.read().rig_positions);
}

// The evaluator keeps the neutral plus the identity part between evaluations: a new identity must replace it.
TEST(RigEvaluator, AChangedIdentityReplacesTheKeptIdentityPart) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), pose(), camera());
  const RigCoefficients other{{0.25f, 0.75f, 1.0f}, {-0.5f, 0.0f, 1.5f, 0.25f}};
  evaluator.evaluate(other, pose(), camera());
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, 4, other, pose(), camera()));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

// Kept identity part or not, zero coefficients skipped or not: a vertex gets the same bits.
TEST(RigEvaluator, AnEvaluationAfterAnotherGivesTheSameBitsAsAFreshOne) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator used(context, rig, 4), fresh(context, rig, 4);
  const RigCoefficients c{{0.0f, 0.75f, 0.0f}, {0.5f, 0.0f, 2.0f, 0.0f}};
  used.evaluate(coefficients(), pose(), camera());
  used.evaluate({{1.0f, 0.0f, 0.5f}, c.identity}, pose(), camera());
  used.evaluate(c, pose(), camera());
  fresh.evaluate(c, pose(), camera());
  EXPECT_EQ(used.read().rig_positions, fresh.read().rig_positions);
  EXPECT_EQ(used.read().camera_positions, fresh.read().camera_positions);
}

TEST(RigEvaluator, ReportsTheKernelTime) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), pose(), camera());
  EXPECT_EQ(evaluator.evaluated_count(), rig.vertex_count);
  EXPECT_GT(evaluator.last_kernel_ms(), 0.0);
}

TEST(RigEvaluator, VerticesBehindTheCameraStillGetCameraPositions) {
  compute::Context context;
  const Rig rig = small_rig();
  Pose behind = pose();
  behind.translation[2] = -60.0;
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), behind, camera());
  const RigEvaluation device = evaluator.read();
  const RigEvaluation twin = evaluate_rig_twin(rig, 4, coefficients(), behind, camera());
  EXPECT_LE(test::max_abs_diff(device.camera_positions, twin.camera_positions), test::kPositionTolerance);
  for (int v = 0; v < rig.vertex_count; ++v) EXPECT_LT(device.camera_positions[3 * v + 2], 0.0f);
}

TEST(RigEvaluator, TooManyExpressionWeightsIsAUsageError) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  try {
    evaluator.evaluate({{0, 0, 0, 0}, {}}, pose(), camera());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(e.message().find("4 expression weights"), std::string::npos) << e.what();
  }
}

TEST(RigEvaluator, MoreIdentityWeightsThanModesIsAUsageError) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 2);
  try {
    evaluator.evaluate({{}, {1, 2, 3}}, pose(), camera());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(e.message().find("3 identity weights"), std::string::npos) << e.what();
  }
}

TEST(RigEvaluator, SubsetIndexOutsideTheRigIsAUsageError) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  for (int bad : {-1, 37}) {
    try {
      evaluator.evaluate(coefficients(), pose(), camera(), {0, bad});
      FAIL() << "expected an error for " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kUsage);
      EXPECT_NE(e.message().find("subset[1] = " + std::to_string(bad)), std::string::npos) << e.what();
    }
  }
}

TEST(RigEvaluator, MoreIdentityModesThanTheRigHasIsAUsageError) {
  compute::Context context;
  const Rig rig = small_rig();
  try {
    RigEvaluator evaluator(context, rig, 5);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_EQ(e.file_path(), "small/rig.json");
  }
}

TEST(RigEvaluator, UnsupportedBlockWidthIsAUsageError) {
  compute::Context context;
  EXPECT_THROW(RigEvaluator(context, small_rig(), 4, RigKernelShape{5, 0}), Error);
}

TEST(RigTwin, RejectsWhatTheEvaluatorRejects) {
  const Rig rig = small_rig();
  EXPECT_THROW(evaluate_rig_twin(rig, 4, {{0, 0, 0, 0}, {}}, pose(), camera()), Error);
  EXPECT_THROW(evaluate_rig_twin(rig, 2, {{}, {1, 2, 3}}, pose(), camera()), Error);
  EXPECT_THROW(evaluate_rig_twin(rig, 4, coefficients(), pose(), camera(), {37}), Error);
  EXPECT_THROW(evaluate_rig_twin(rig, 5, coefficients(), pose(), camera()), Error);
}

// The twin is the reference, so it is checked against the geometry computed plainly in double.
TEST(RigTwin, MatchesDoublePrecisionGeometry) {
  const Rig rig = small_rig();
  const RigCoefficients c = coefficients();
  const RigEvaluation twin = evaluate_rig_twin(rig, 4, c, pose(), distorted_camera());
  const std::size_t values = 3 * rig.vertex_count;
  for (int v = 0; v < rig.vertex_count; ++v) {
    Vec3 x;
    for (int k = 0; k < 3; ++k) {
      x[k] = rig.neutral[3 * v + k];
      for (int m = 0; m < 4; ++m) x[k] += double(c.identity[m]) * rig.identity_deltas[m * values + 3 * v + k];
      for (int e = 0; e < 3; ++e)
        x[k] += double(c.expressions[e]) * rig.expression_deltas[e * values + 3 * v + k];
      EXPECT_NEAR(twin.rig_positions[3 * v + k], x[k], test::kPositionTolerance);
    }
    const Vec3 x_cam = pose().to_camera(x);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(twin.camera_positions[3 * v + k], x_cam[k], test::kPositionTolerance);
    const auto pixel = project(distorted_camera(), x_cam);
    EXPECT_NEAR(twin.pixels[2 * v + 0], pixel[0], test::kPixelTolerance);
    EXPECT_NEAR(twin.pixels[2 * v + 1], pixel[1], test::kPixelTolerance);
  }
}

// Negative control: one coefficient off by 1% must be caught by the tolerances the tests use.
TEST(RigTwin, ComparisonCatchesOneWrongCoefficient) {
  compute::Context context;
  const Rig rig = small_rig();
  RigEvaluator evaluator(context, rig, 4);
  evaluator.evaluate(coefficients(), pose(), camera());
  RigCoefficients wrong = coefficients();
  wrong.expressions[2] += 0.01f;
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, 4, wrong, pose(), camera()));
  EXPECT_FALSE(diff.within_tolerance()) << diff;
}

}  // namespace
}  // namespace facelab
