/* Head pose and pinhole projection of DESIGN.md §4 in float, written once for the kernels and their C++
   twins: X_cam = R·X + t, then u = fx·x_d + cx, v = fy·y_d + cy on the radially distorted normalised
   coordinates (x_d, y_d) = (x/z, y/z)·(1 + k1 r² + k2 r⁴). With k1 = k2 = 0 the factor is exactly 1. */
#ifndef FACELAB_SHARED_PROJECTION_H
#define FACELAB_SHARED_PROJECTION_H

#include "shared/portable.h"

/* pose: [R | t] as 3 rows of 4 floats. */
FL_FN void fl_to_camera(const float* pose, const float* x, float* x_cam) {
  for (int r = 0; r < 3; ++r) {
    const float* row = pose + 4 * r;
    x_cam[r] = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3];
  }
}

/* camera: fx, fy, cx, cy, k1, k2. A point at z <= 0 gets a meaningless (possibly infinite) pixel. */
FL_FN void fl_project(const float* camera, const float* x_cam, float* pixel) {
  const float xn = x_cam[0] / x_cam[2];
  const float yn = x_cam[1] / x_cam[2];
  const float r2 = xn * xn + yn * yn;
  const float radial = 1.0f + camera[4] * r2 + camera[5] * (r2 * r2);
  pixel[0] = camera[0] * (xn * radial) + camera[2];
  pixel[1] = camera[1] * (yn * radial) + camera[3];
}

#endif
