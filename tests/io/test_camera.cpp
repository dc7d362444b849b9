#include "facelab/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace facelab {
namespace {

using Jacobian = std::array<std::array<double, 3>, 2>;

constexpr double kPi = 3.14159265358979323846;

Intrinsics test_camera() {
  Intrinsics k;
  k.fx = 100.0;
  k.fy = 120.0;
  k.cx = 50.0;
  k.cy = 40.0;
  k.width = 100;
  k.height = 80;
  return k;
}

// The largest difference between `jacobian` and central finite differences of project() at x_cam, relative
// to the largest entry: what every analytic Jacobian in FaceLab is held to.
double jacobian_error(const Intrinsics& k, const Vec3& x_cam, const Jacobian& jacobian) {
  const double h = 1e-6;
  double worst = 0.0, scale = 0.0;
  for (int col = 0; col < 3; ++col) {
    Vec3 plus = x_cam, minus = x_cam;
    plus[col] += h;
    minus[col] -= h;
    const auto up = project(k, plus);
    const auto um = project(k, minus);
    for (int row = 0; row < 2; ++row) {
      const double numeric = (up[row] - um[row]) / (2.0 * h);
      worst = std::max(worst, std::abs(numeric - jacobian[row][col]));
      scale = std::max(scale, std::abs(numeric));
    }
  }
  return worst / scale;
}

double orthonormality_error(const Mat3& m) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += m[k][i] * m[k][j];
      worst = std::max(worst, std::abs(dot - (i == j ? 1.0 : 0.0)));
    }
  return worst;
}

double determinant(const Mat3& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

const Vec3 kOffAxisPoint{3.0, -2.0, 20.0};

}  // namespace

TEST(Projection, ProjectsAKnownPoint) {
  const auto uv = project(test_camera(), {1.0, 2.0, 4.0});
  EXPECT_DOUBLE_EQ(uv[0], 100.0 * 0.25 + 50.0);
  EXPECT_DOUBLE_EQ(uv[1], 120.0 * 0.5 + 40.0);
}

TEST(Projection, PointOnTheOpticalAxisLandsOnTheCentredPrincipalPoint) {
  const Intrinsics k = Intrinsics::from_fov_y(40.0, 176, 144);
  EXPECT_DOUBLE_EQ(k.cx, 88.0);
  EXPECT_DOUBLE_EQ(k.cy, 72.0);
  const auto uv = project(k, {0.0, 0.0, 50.0});
  EXPECT_DOUBLE_EQ(uv[0], 88.0);
  EXPECT_DOUBLE_EQ(uv[1], 72.0);
}

TEST(Projection, FovYGivesFocalLengthFromHalfHeight) {
  const Intrinsics k = Intrinsics::from_fov_y(40.0, 176, 144, 1.5);
  EXPECT_DOUBLE_EQ(k.fy, 72.0 / std::tan(20.0 * kPi / 180.0));
  EXPECT_DOUBLE_EQ(k.fx, 1.5 * k.fy);
}

TEST(Projection, RadialDistortionScalesNormalisedCoordinates) {
  Intrinsics k = test_camera();
  k.distortion = Distortion{0.1, 0.01};
  const double x = 0.5, y = 0.25, r2 = x * x + y * y, f = 1.0 + 0.1 * r2 + 0.01 * r2 * r2;
  const auto uv = project(k, {x * 8.0, y * 8.0, 8.0});
  EXPECT_NEAR(uv[0], 100.0 * x * f + 50.0, 1e-12);
  EXPECT_NEAR(uv[1], 120.0 * y * f + 40.0, 1e-12);
}

TEST(Pyramid, LevelOneProjectsToExactlyHalfTheCoordinates) {
  const Intrinsics k0 = test_camera();
  const Intrinsics k1 = k0.pyramid_level(1);
  const auto uv0 = project(k0, kOffAxisPoint);
  const auto uv1 = project(k1, kOffAxisPoint);
  EXPECT_EQ(uv1[0], uv0[0] / 2.0);
  EXPECT_EQ(uv1[1], uv0[1] / 2.0);
}

TEST(Pyramid, LevelSizesRoundUp) {
  Intrinsics k = test_camera();
  k.width = 177;
  k.height = 145;
  EXPECT_EQ(k.pyramid_level(1).width, 89);
  EXPECT_EQ(k.pyramid_level(1).height, 73);
  EXPECT_EQ(k.pyramid_level(2).width, 45);
  EXPECT_EQ(k.pyramid_level(2).height, 37);
  EXPECT_EQ(k.pyramid_level(0).width, 177);
}

TEST(Proxy, ScaledIntrinsicsFollowEachAxis) {
  const Intrinsics k = test_camera().scaled_to(50, 20);
  EXPECT_DOUBLE_EQ(k.fx, 50.0);
  EXPECT_DOUBLE_EQ(k.cx, 25.0);
  EXPECT_DOUBLE_EQ(k.fy, 30.0);
  EXPECT_DOUBLE_EQ(k.cy, 10.0);
  EXPECT_EQ(k.width, 50);
  EXPECT_EQ(k.height, 20);
}

TEST(Rotation, ExpSo3IsOrthonormalWithDeterminantOne) {
  for (const Vec3& r : {Vec3{0.3, -0.2, 0.1}, Vec3{2.0, 1.0, -0.5}, Vec3{1e-5, 0.0, 2e-5}, Vec3{0, 0, 0}}) {
    const Mat3 m = exp_so3(r);
    EXPECT_LT(orthonormality_error(m), 1e-14);
    EXPECT_NEAR(determinant(m), 1.0, 1e-14);
  }
}

TEST(Rotation, QuarterTurnAboutZMapsXToY) {
  const Mat3 m = exp_so3({0.0, 0.0, kPi / 2.0});
  const Mat3 expected{{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], expected[i][j], 1e-15) << i << "," << j;
}

TEST(Rotation, SeriesNearZeroAgreesWithTheClosedForm) {
  // Just inside the series' range, against Rodrigues in long double.
  const Vec3 r{0.6e-4, -0.5e-4, 0.4e-4};
  const long double t = std::sqrt(static_cast<long double>(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]));
  const long double a = std::sin(t) / t, b = (1.0L - std::cos(t)) / (t * t);
  const long double hat[3][3] = {{0, -r[2], r[1]}, {r[2], 0, -r[0]}, {-r[1], r[0], 0}};
  const Mat3 m = exp_so3(r);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      long double hat2 = 0;
      for (int k = 0; k < 3; ++k) hat2 += hat[i][k] * hat[k][j];
      const long double expected = (i == j ? 1.0L : 0.0L) + a * hat[i][j] + b * hat2;
      EXPECT_NEAR(m[i][j], static_cast<double>(expected), 1e-15);
    }
}

TEST(Rotation, LogSo3InvertsExpSo3) {
  for (const Vec3& r : {Vec3{0.3, -0.2, 0.1}, Vec3{2.0, 1.0, -0.5}, Vec3{1e-9, 0.0, 2e-9}, Vec3{0, 0, 0}}) {
    const Vec3 back = log_so3(exp_so3(r));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[c], r[c], 1e-9) << c;
  }
}

// Ry(yaw)·Rx(pitch)·Rz(roll): a pure yaw is a turn about y, and the roll applies first. The expected matrix
// is that product multiplied out by hand, so neither multiply() nor exp_so3() builds it.
TEST(Rotation, YawPitchRollComposesAboutTheCameraAxesInThatOrder) {
  const Vec3 yaw = yaw_pitch_roll(30, 0, 0);
  EXPECT_NEAR(yaw[0], 0, 1e-15);
  EXPECT_NEAR(yaw[1], kPi / 6, 1e-12);
  EXPECT_NEAR(yaw[2], 0, 1e-15);
  const Mat3 m = exp_so3(yaw_pitch_roll(20, 10, 5));
  const double ca = std::cos(20 * kPi / 180), sa = std::sin(20 * kPi / 180);
  const double cb = std::cos(10 * kPi / 180), sb = std::sin(10 * kPi / 180);
  const double cc = std::cos(5 * kPi / 180), sc = std::sin(5 * kPi / 180);
  const Mat3 expected{{{ca * cc + sa * sb * sc, sa * sb * cc - ca * sc, sa * cb},
                       {cb * sc, cb * cc, -sb},
                       {ca * sb * sc - sa * cc, sa * sc + ca * sb * cc, ca * cb}}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], expected[i][j], 1e-12) << i << "," << j;
}

TEST(Pose, ZeroRotationTurnsRigAxesIntoCameraAxes) {
  Pose pose;
  pose.translation = {0.0, 0.0, 60.0};
  const Vec3 x = pose.to_camera({1.0, 2.0, 3.0});
  EXPECT_DOUBLE_EQ(x[0], 1.0);
  EXPECT_DOUBLE_EQ(x[1], -2.0);
  EXPECT_DOUBLE_EQ(x[2], 57.0);
}

TEST(Pose, MatrixIsExpOfRotationTimesRigToCameraAxes) {
  Pose pose;
  pose.rotation = {0.0, kPi / 2.0, 0.0};
  const Mat3 m = pose.matrix();
  // A quarter turn about camera y after R₀: rig +x (the subject's left) ends up facing away, along −z.
  EXPECT_NEAR(m[2][0], -1.0, 1e-15);
  EXPECT_NEAR(m[1][1], -1.0, 1e-15);
  EXPECT_NEAR(m[0][2], -1.0, 1e-15);
}

// DESIGN.md §4 on a rotation with no symmetry to hide an error: r a third of a turn about (1, 1, 1)/√3,
// Exp(r) taking x to y, y to z and z to x, so R = Exp(r)·R₀ = [[0, 0, −1], [1, 0, 0], [0, −1, 0]] (R₀·Exp(r),
// Exp(−r)·R₀ and the transpose all differ from it), and X_cam = R·X_rig + t.
TEST(Pose, MatrixAndTransformFollowTheDesignOnAGeneralRotation) {
  Pose pose;
  const double angle = 2 * kPi / 3 / std::sqrt(3.0);
  pose.rotation = {angle, angle, angle};
  pose.translation = {0.5, -1.0, 60.0};
  const Mat3 expected{{{0, 0, -1}, {1, 0, 0}, {0, -1, 0}}};
  const Mat3 m = pose.matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], expected[i][j], 1e-15) << i << "," << j;
  const Vec3 x = pose.to_camera({1.0, 2.0, 3.0});
  EXPECT_NEAR(x[0], 0.5 - 3.0, 1e-14);
  EXPECT_NEAR(x[1], -1.0 + 1.0, 1e-14);
  EXPECT_NEAR(x[2], 60.0 - 2.0, 1e-14);
}

TEST(ProjectionJacobian, MatchesCentralDifferences) {
  EXPECT_LT(jacobian_error(test_camera(), kOffAxisPoint, project_jacobian(test_camera(), kOffAxisPoint)), 1e-7);
}

TEST(ProjectionJacobian, MatchesCentralDifferencesWithDistortion) {
  Intrinsics k = test_camera();
  k.distortion = Distortion{-0.3, 0.12};
  const Vec3 x{6.0, -4.0, 10.0};
  EXPECT_LT(jacobian_error(k, x, project_jacobian(k, x)), 1e-7);
}

TEST(ProjectionJacobian, CheckRejectsAJacobianWithOneSignFlipped) {
  Intrinsics k = test_camera();
  k.distortion = Distortion{-0.3, 0.12};
  const Vec3 x{6.0, -4.0, 10.0};
  Jacobian wrong = project_jacobian(k, x);
  wrong[0][2] = -wrong[0][2];
  EXPECT_GT(jacobian_error(k, x, wrong), 1e-2);
}

TEST(ProjectionJacobian, CheckRejectsAJacobianThatIgnoresDistortion) {
  Intrinsics k = test_camera();
  const Vec3 x{6.0, -4.0, 10.0};
  const Jacobian undistorted = project_jacobian(k, x);
  k.distortion = Distortion{-0.3, 0.12};
  EXPECT_GT(jacobian_error(k, x, undistorted), 1e-2);
}

}  // namespace facelab

namespace facelab {

TEST(RotationDifference, IsTheAngleBetweenTwoHeadOrientations) {
  Pose a, b;
  a.rotation = {0.0, 0.3, 0.0};
  b.rotation = {0.0, 0.3 + 10.0 * 3.14159265358979323846 / 180.0, 0.0};
  EXPECT_NEAR(rotation_difference_deg(a, b), 10.0, 1e-9);
  EXPECT_NEAR(rotation_difference_deg(b, a), 10.0, 1e-9);
  EXPECT_NEAR(rotation_difference_deg(a, a), 0.0, 1e-6);
  a.translation = {5, 0, 60};  // translation plays no part
  EXPECT_NEAR(rotation_difference_deg(a, b), 10.0, 1e-9);
}

}  // namespace facelab
