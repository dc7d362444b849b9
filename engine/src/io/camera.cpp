#include "facelab/camera.h"

#include <algorithm>

#include <cmath>

namespace facelab {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotation about camera axis `axis` (0 x, 1 y, 2 z) by `angle` radians.
Mat3 axis_rotation(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  Mat3 m{};
  m[axis][axis] = 1;
  m[i][i] = c;
  m[i][j] = -s;
  m[j][i] = s;
  m[j][j] = c;
  return m;
}

}  // namespace

Mat3 multiply(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

Vec3 rotate(const Mat3& r, const Vec3& x) {
  return {r[0][0] * x[0] + r[0][1] * x[1] + r[0][2] * x[2], r[1][0] * x[0] + r[1][1] * x[1] + r[1][2] * x[2],
          r[2][0] * x[0] + r[2][1] * x[1] + r[2][2] * x[2]};
}

Vec3 log_so3(const Mat3& r) {
  const Vec3 axis{r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]};
  const double cosine = std::clamp(0.5 * (r[0][0] + r[1][1] + r[2][2] - 1.0), -1.0, 1.0);
  const double angle = std::acos(cosine);
  // θ / (2 sin θ) → 1/2 as θ → 0.
  const double scale = angle < 1e-8 ? 0.5 : angle / (2.0 * std::sin(angle));
  return {scale * axis[0], scale * axis[1], scale * axis[2]};
}

Vec3 yaw_pitch_roll(double yaw_deg, double pitch_deg, double roll_deg) {
  const double degree = kPi / 180;
  return log_so3(multiply(axis_rotation(1, yaw_deg * degree),
                          multiply(axis_rotation(0, pitch_deg * degree), axis_rotation(2, roll_deg * degree))));
}

Intrinsics Intrinsics::from_fov_y(double fov_y_deg, int width, int height, double pixel_aspect) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fov_y_deg * kPi / 180.0);
  k.fx = k.fy * pixel_aspect;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

Intrinsics Intrinsics::pyramid_level(int level) const {
  Intrinsics k = *this;
  const double s = std::ldexp(1.0, -level);
  k.fx *= s;
  k.fy *= s;
  k.cx *= s;
  k.cy *= s;
  const int step = 1 << level;
  k.width = (width + step - 1) / step;
  k.height = (height + step - 1) / step;
  return k;
}

Intrinsics Intrinsics::scaled_to(int new_width, int new_height) const {
  Intrinsics k = *this;
  const double sx = static_cast<double>(new_width) / width;
  const double sy = static_cast<double>(new_height) / height;
  k.fx *= sx;
  k.cx *= sx;
  k.fy *= sy;
  k.cy *= sy;
  k.width = new_width;
  k.height = new_height;
  return k;
}

Mat3 rig_to_camera_axes() { return {{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}}; }

Mat3 exp_so3(const Vec3& r) {
  // R = I + a·[r]× + b·[r]×² with a = sin θ/θ and b = (1 − cos θ)/θ², both written without dividing by θ
  // so that the rotation stays smooth (and differentiable) through r = 0.
  const double theta2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  double a, b;
  if (theta2 < 1e-8) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  const Mat3 hat{{{0, -r[2], r[1]}, {r[2], 0, -r[0]}, {-r[1], r[0], 0}}};
  const Mat3 hat2 = multiply(hat, hat);
  Mat3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = (i == j ? 1.0 : 0.0) + a * hat[i][j] + b * hat2[i][j];
  return m;
}

Mat3 left_jacobian_so3(const Vec3& r) {
  // J_l = I + b·[r]× + c·[r]×² with b = (1 − cos θ)/θ² and c = (θ − sin θ)/θ³, series near 0 as in exp_so3.
  const double theta2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  double b, c;
  if (theta2 < 1e-8) {
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    const double theta = std::sqrt(theta2);
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Mat3 hat{{{0, -r[2], r[1]}, {r[2], 0, -r[0]}, {-r[1], r[0], 0}}};
  const Mat3 hat2 = multiply(hat, hat);
  Mat3 m{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = (i == j ? 1.0 : 0.0) + b * hat[i][j] + c * hat2[i][j];
  return m;
}

Mat3 Pose::matrix() const { return multiply(exp_so3(rotation), rig_to_camera_axes()); }

Vec3 Pose::to_camera(const Vec3& x_rig) const {
  const Mat3 m = matrix();
  Vec3 x = translation;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x[i] += m[i][j] * x_rig[j];
  return x;
}

std::array<double, 2> project(const Intrinsics& k, const Vec3& x_cam) {
  double x = x_cam[0] / x_cam[2];
  double y = x_cam[1] / x_cam[2];
  if (k.distortion) {
    const double r2 = x * x + y * y;
    const double f = 1.0 + k.distortion->k1 * r2 + k.distortion->k2 * r2 * r2;
    x *= f;
    y *= f;
  }
  return {k.fx * x + k.cx, k.fy * y + k.cy};
}

std::array<std::array<double, 3>, 2> project_jacobian(const Intrinsics& k, const Vec3& x_cam) {
  const double inv_z = 1.0 / x_cam[2];
  const double x = x_cam[0] * inv_z;
  const double y = x_cam[1] * inv_z;
  // ∂(x, y)/∂X_cam of the normalised coordinates.
  const double n[2][3] = {{inv_z, 0.0, -x * inv_z}, {0.0, inv_z, -y * inv_z}};
  // ∂(x_d, y_d)/∂(x, y) of the distortion: x_d = x·f(r²), so ∂x_d/∂x = f + 2x²f', ∂x_d/∂y = 2xy f'.
  double d[2][2] = {{1.0, 0.0}, {0.0, 1.0}};
  if (k.distortion) {
    const double r2 = x * x + y * y;
    const double f = 1.0 + k.distortion->k1 * r2 + k.distortion->k2 * r2 * r2;
    const double df = k.distortion->k1 + 2.0 * k.distortion->k2 * r2;
    d[0][0] = f + 2.0 * x * x * df;
    d[0][1] = 2.0 * x * y * df;
    d[1][0] = 2.0 * x * y * df;
    d[1][1] = f + 2.0 * y * y * df;
  }
  const double scale[2] = {k.fx, k.fy};
  std::array<std::array<double, 3>, 2> j{};
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 3; ++col)
      j[row][col] = scale[row] * (d[row][0] * n[0][col] + d[row][1] * n[1][col]);
  return j;
}

double rotation_difference_deg(const Pose& a, const Pose& b) {
  const Mat3 ra = a.matrix(), rb = b.matrix();
  double trace = 0;  // trace(Ra·Rbᵀ) = 1 + 2·cos(angle)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) trace += ra[i][j] * rb[i][j];
  return std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

}  // namespace facelab
