#include "facelab/damped_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace facelab {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// H = [[4, 2, 0], [2, 9, 3], [0, 3, 16]] (row-major), symmetric positive definite.
const std::vector<double> kHessian{4, 2, 0, 2, 9, 3, 0, 3, 16};

}  // namespace

TEST(FreeColumns, AColumnAtABoundIsHeldOnlyWhenItsGradientPushesOutward) {
  const std::vector<double> x{0, 1, 0, 1, 0.5}, lo{0, 0, 0, 0, 0}, hi{1, 1, 1, 1, 1};
  // At lo pushed out, at hi pushed out, at lo pulled in, at hi pulled in, inside pushed.
  const std::vector<double> gradient{1, -1, -1, 1, 1};
  EXPECT_EQ(free_columns(x, lo, hi, gradient), (std::vector<int>{2, 3, 4}));
}

TEST(ScaledNormalEquations, EveryEntryIsScaledByItsRowAndColumnCurvature) {
  const std::vector<double> g{1, 2, 3};
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {0, 1, 2});
  const double d[3] = {2, 3, 4};
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(s.scale[i], d[i]);
    EXPECT_DOUBLE_EQ(s.gradient[i], g[i] / d[i]);
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(s.hessian[3 * i + j], kHessian[3 * i + j] / (d[i] * d[j])) << i << "," << j;
  }
}

TEST(ScaledNormalEquations, OnlyTheFreeColumnsEnterInTheirOrder) {
  const std::vector<double> g{1, 2, 3};
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {0, 2});
  ASSERT_EQ(s.hessian.size(), 4u);
  EXPECT_DOUBLE_EQ(s.hessian[1], 0.0);  // H(0, 2)
  EXPECT_DOUBLE_EQ(s.hessian[3], 1.0);
  EXPECT_DOUBLE_EQ(s.gradient[1], 3.0 / 4.0);
}

TEST(ScaledNormalEquations, AnUndampedStepIsTheNewtonStep) {
  const std::vector<double> g{1, 2, 3}, x{10, 20, 30}, lo(3, -kInf), hi(3, kInf);
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {0, 1, 2});
  const std::vector<double> moved = s.step(x, 0.0, lo, hi);
  // H (moved − x) = −g.
  for (int i = 0; i < 3; ++i) {
    double r = g[i];
    for (int j = 0; j < 3; ++j) r += kHessian[3 * i + j] * (moved[j] - x[j]);
    EXPECT_NEAR(r, 0.0, 1e-12) << i;
  }
}

TEST(ScaledNormalEquations, DampingShortensTheStepAndTheBoxClampsIt) {
  const std::vector<double> g{1, 2, 3}, x{0, 0, 0}, lo(3, -kInf), hi(3, kInf);
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {0, 1, 2});
  const std::vector<double> newton = s.step(x, 0.0, lo, hi), damped = s.step(x, 10.0, lo, hi);
  double newton_norm = 0, damped_norm = 0;
  for (int i = 0; i < 3; ++i) newton_norm += newton[i] * newton[i], damped_norm += damped[i] * damped[i];
  EXPECT_LT(damped_norm, newton_norm);
  const std::vector<double> boxed = s.step(x, 0.0, {-0.01, -kInf, -kInf}, hi);
  EXPECT_DOUBLE_EQ(boxed[0], -0.01);
  EXPECT_DOUBLE_EQ(boxed[1], newton[1]);
}

TEST(ScaledNormalEquations, HeldColumnsDoNotMove) {
  const std::vector<double> g{1, 2, 3}, x{5, 6, 7}, lo(3, -kInf), hi(3, kInf);
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {1});
  const std::vector<double> moved = s.step(x, 0.0, lo, hi);
  EXPECT_EQ(moved[0], 5.0);
  EXPECT_EQ(moved[2], 7.0);
  EXPECT_DOUBLE_EQ(moved[1], 6.0 - 2.0 / 9.0);
}

TEST(ScaledNormalEquations, TheNewtonStepsModelDecreaseIsHalfOfGTimesHInverseG) {
  const std::vector<double> g{1, 2, 3}, x{0, 0, 0}, lo(3, -kInf), hi(3, kInf);
  const ScaledNormalEquations s = ScaledNormalEquations::of(kHessian.data(), 3, g.data(), {0, 1, 2});
  const std::vector<double> newton = s.step(x, 0.0, lo, hi);
  // H⁻¹g is −newton, so ½ gᵀH⁻¹g = −½ gᵀ newton.
  double expected = 0;
  for (int i = 0; i < 3; ++i) expected -= 0.5 * g[i] * newton[i];
  EXPECT_NEAR(s.model_decrease(x, newton), expected, 1e-12);
  EXPECT_GT(expected, 0.0);
  EXPECT_DOUBLE_EQ(s.model_decrease(x, x), 0.0);
}

}  // namespace facelab
