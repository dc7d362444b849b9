// Rig evaluation on the ICT rig (53 expressions, 50 identity modes): device against twin for random
// coefficients, subsets against the full evaluation, and a negative control on the tolerance.
#include <gtest/gtest.h>

#include <random>

#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "rig_comparison.h"
#include "support/test_support.h"

namespace facelab {
namespace {

using test::compare;

constexpr int kIdentityModes = 50;

const Rig& ict_rig() {
  static const Rig rig = [] {
    RigLoadOptions options;
    options.identity_modes = kIdentityModes;
    return load_rig(test::ict_rig_path(), options);
  }();
  return rig;
}

// α ~ N(0, 1) (the rig's prior), w ~ U[0, 1].
RigCoefficients random_coefficients(const Rig& rig, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> identity(0.0f, 1.0f);
  std::uniform_real_distribution<float> weight(0.0f, 1.0f);
  RigCoefficients c;
  for (int j = 0; j < rig.expression_count(); ++j) c.expressions.push_back(weight(random));
  for (int k = 0; k < kIdentityModes; ++k) c.identity.push_back(identity(random));
  return c;
}

Pose turned_head() {
  Pose p;
  p.rotation = {0.15, -0.4, 0.05};
  p.translation = {0.5, 1.0, 55.0};
  return p;
}

Intrinsics hd_camera() { return Intrinsics::from_fov_y(30.0, 1920, 1080); }

class IctRigEvaluation : public ::testing::TestWithParam<unsigned> {};

TEST_P(IctRigEvaluation, MatchesTheTwinForRandomCoefficients) {
  const Rig& rig = ict_rig();
  ASSERT_EQ(rig.identity_count(), kIdentityModes);
  compute::Context context;
  RigEvaluator evaluator(context, rig, kIdentityModes);
  const RigCoefficients c = random_coefficients(rig, GetParam());
  evaluator.evaluate(c, turned_head(), hd_camera());
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, kIdentityModes, c, turned_head(), hd_camera()));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

INSTANTIATE_TEST_SUITE_P(Seeds, IctRigEvaluation, ::testing::Values(1u, 2u, 3u));

TEST(IctRigEvaluation, LandmarkSubsetEqualsTheFullEvaluation) {
  const Rig& rig = ict_rig();
  compute::Context context;
  RigEvaluator evaluator(context, rig, kIdentityModes);
  const RigCoefficients c = random_coefficients(rig, 4);
  evaluator.evaluate(c, turned_head(), hd_camera());
  const RigEvaluation full = evaluator.read();
  const std::vector<int>& landmarks = rig.landmarks.at("ibug68");
  evaluator.evaluate(c, turned_head(), hd_camera(), landmarks);
  const RigEvaluation part = evaluator.read();
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const int v = landmarks[i];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(part.rig_positions[3 * i + k], full.rig_positions[3 * v + k]);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(part.pixels[2 * i + k], full.pixels[2 * v + k]);
  }
}

// Negative control: the smallest change that matters (one weight off by 0.01) fails the comparison.
TEST(IctRigEvaluation, ComparisonCatchesOneWrongWeight) {
  const Rig& rig = ict_rig();
  compute::Context context;
  RigEvaluator evaluator(context, rig, kIdentityModes);
  const RigCoefficients c = random_coefficients(rig, 5);
  evaluator.evaluate(c, turned_head(), hd_camera());
  RigCoefficients wrong = c;
  wrong.expressions[rig.expression_index("jawOpen")] += 0.01f;
  const auto diff = compare(evaluator.read(), evaluate_rig_twin(rig, kIdentityModes, wrong, turned_head(), hd_camera()));
  EXPECT_FALSE(diff.within_tolerance()) << diff;
}

}  // namespace
}  // namespace facelab
