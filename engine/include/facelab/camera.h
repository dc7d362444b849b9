// The pinhole camera and head pose of DESIGN.md §4: X_cam = R·X_rig + t with R = Exp(r)·R₀,
// u = fx·x/z + cx, v = fy·y/z + cy in continuous pixel coordinates, and the derivatives the solver needs.
#pragma once

#include <array>
#include <optional>

namespace facelab {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<std::array<double, 3>, 3>;  // row-major: m[row][col]

struct Distortion {
  // OpenCV radial model on normalised coordinates: x_d = x·(1 + k1 r² + k2 r⁴).
  double k1 = 0.0, k2 = 0.0;
};

struct Intrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  int width = 0, height = 0;
  std::optional<Distortion> distortion;

  // fy = (H/2)/tan(fov_y/2), fx = fy·pixel_aspect, principal point at the centre (W/2, H/2).
  static Intrinsics from_fov_y(double fov_y_deg, int width, int height, double pixel_aspect = 1.0);
  // Pyramid level l: size ⌈W/2ˡ⌉ × ⌈H/2ˡ⌉, K_l = diag(2⁻ˡ, 2⁻ˡ, 1)·K (exact in continuous coordinates).
  Intrinsics pyramid_level(int level) const;
  // The same camera for a proxy plate of another size (fx, cx scale with width, fy, cy with height).
  Intrinsics scaled_to(int new_width, int new_height) const;
};

// R₀ = diag(1, −1, −1): rig axes (+y up, +z toward the viewer) to camera axes (+y down, +z forward).
Mat3 rig_to_camera_axes();
// Rodrigues: the rotation matrix of axis-angle r (radians); exact near r = 0.
Mat3 exp_so3(const Vec3& r);
// The left Jacobian of SO(3): Exp(r + δ) ≈ Exp(J_l(r)·δ)·Exp(r), so ∂(Exp(r)·y)/∂r = −[Exp(r)·y]× J_l(r): how the
// solver differentiates through the stored axis-angle r itself (DESIGN.md §4: r is what is solved).
Mat3 left_jacobian_so3(const Vec3& r);
// Its inverse for rotations by less than π: the axis-angle vector of r.
Vec3 log_so3(const Mat3& r);
// The axis-angle vector of Ry(yaw)·Rx(pitch)·Rz(roll) about the camera's axes (degrees): how synthetic shots
// and calibration views turn a head (performance.h).
Vec3 yaw_pitch_roll(double yaw_deg, double pitch_deg, double roll_deg);
Mat3 multiply(const Mat3& a, const Mat3& b);
Vec3 rotate(const Mat3& r, const Vec3& x);

struct Pose {
  Vec3 rotation{0, 0, 0};     // r, axis-angle in radians, applied after R₀
  Vec3 translation{0, 0, 0};  // t, rig units
  Mat3 matrix() const;        // R = Exp(r)·R₀
  Vec3 to_camera(const Vec3& x_rig) const;
};

// The angle in degrees of the rotation that takes b's orientation to a's (0 for equal rotations): how far
// a solved head pose is turned from the truth.
double rotation_difference_deg(const Pose& a, const Pose& b);

// Projection of a camera-space point (z > 0) to pixels, with distortion when the intrinsics have it.
std::array<double, 2> project(const Intrinsics& k, const Vec3& x_cam);
// ∂(u, v)/∂X_cam as a 2×3 row-major matrix.
std::array<std::array<double, 3>, 2> project_jacobian(const Intrinsics& k, const Vec3& x_cam);

}  // namespace facelab
