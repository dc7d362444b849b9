/* Area-weighted vertex normals (DESIGN.md §5), written once for kernels/normals.cl and compute_normals_twin:
   the sum over a vertex's incident triangles, in the order given (increasing triangle id), of
   (p1 − p0) × (p2 − p0), whose length is twice the triangle's area; then normalised, or 0 when the sum is; and
   the exact derivative of both along a motion of the positions (kernels/normal_derivatives.cl). */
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

/* Returns |sum|, which the derivative below needs. */
FL_FN float normals_normalise(const float* sum, float* normal) {
  const float length = NORMALS_SQRT(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
  const float scale = length > 0.0f ? 1.0f / length : 0.0f;
  normal[0] = sum[0] * scale;
  normal[1] = sum[1] * scale;
  normal[2] = sum[2] * scale;
  return length;
}

/* The two derivatives below are written once over the type T of a motion's component: float, and in
   kernels/normal_derivatives.cl a run of columns at once (shared/lanes.h), whose lanes then do float's
   operations in float's order. NORMALS_DEFINE_DERIVATIVES(suffix, T) defines normals_*_derivative##suffix. */
#define NORMALS_DEFINE_DERIVATIVES(SUFFIX, T)                                                                    \
  /* normals_add_triangle's term differentiated along d_k, the motion of corner p_k: (d1 − d0) × b + a × (d2 −   \
     d0). */                                                                                                     \
  FL_FN void normals_add_triangle_derivative##SUFFIX(const float* p0, const float* p1, const float* p2,           \
                                                     const T* d0, const T* d1, const T* d2, T* sum) {            \
    const float a[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};                                            \
    const float b[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};                                            \
    const T da[3] = {d1[0] - d0[0], d1[1] - d0[1], d1[2] - d0[2]};                                               \
    const T db[3] = {d2[0] - d0[0], d2[1] - d0[1], d2[2] - d0[2]};                                               \
    sum[0] = sum[0] + ((da[1] * b[2] - da[2] * b[1]) + (a[1] * db[2] - a[2] * db[1]));                           \
    sum[1] = sum[1] + ((da[2] * b[0] - da[0] * b[2]) + (a[2] * db[0] - a[0] * db[2]));                           \
    sum[2] = sum[2] + ((da[0] * b[1] - da[1] * b[0]) + (a[0] * db[1] - a[1] * db[0]));                           \
  }                                                                                                              \
  /* normals_normalise differentiated along `dsum`, from its normal n and length |sum|: (I − n nᵀ) dsum / |sum|, \
     or 0 when the sum is. Also the sample normal's chain in shared/linearize.h (fl_normal_chain). */            \
  FL_FN void normals_normalise_derivative##SUFFIX(const float* n, float length, const T* dsum, T* dnormal) {      \
    const float scale = length > 0.0f ? 1.0f / length : 0.0f;                                                    \
    const T along = (n[0] * dsum[0] + n[1] * dsum[1]) + n[2] * dsum[2];                                          \
    for (int c = 0; c < 3; ++c) dnormal[c] = (dsum[c] - along * n[c]) * scale;                                   \
  }

NORMALS_DEFINE_DERIVATIVES(, float)

#endif
