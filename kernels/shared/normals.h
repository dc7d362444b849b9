/* Area-weighted vertex normals (DESIGN.md §5), written once for kernels/normals.cl and compute_normals_twin:
   the sum over a vertex's incident triangles, in the order given (increasing triangle id), of
   (p1 − p0) × (p2 − p0), whose length is twice the triangle's area; then normalised, or 0 when the sum is. */
#ifndef FACELAB_SHARED_NORMALS_H
#define FACELAB_SHARED_NORMALS_H

#include "shared/portable.h"

#ifdef __OPENCL_VERSION__
#define NORMALS_SQRT sqrt
#else
#include <cmath>
#define NORMALS_SQRT std::sqrt
#endif

FL_FN void normals_add_triangle(const float* p0, const float* p1, const float* p2, float* sum) {
  const float a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
  const float b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  sum[0] = sum[0] + (a[1] * b[2] - a[2] * b[1]);
  sum[1] = sum[1] + (a[2] * b[0] - a[0] * b[2]);
  sum[2] = sum[2] + (a[0] * b[1] - a[1] * b[0]);
}

FL_FN void normals_normalise(const float* sum, float* normal) {
  const float length = NORMALS_SQRT(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
  const float scale = length > 0.0f ? 1.0f / length : 0.0f;
  normal[0] = sum[0] * scale;
  normal[1] = sum[1] * scale;
  normal[2] = sum[2] * scale;
}

#endif
