/* Rig evaluation (DESIGN.md §5): X = N + Σ_k α_k ΔI_k + Σ_j w_j ΔE_j, then X_cam = R·X + t and its pixel.
   Twin: evaluate_rig_twin in engine/src/render/rig_eval.cpp, which sums in the same order.

   Layout (set up by RigEvaluator): `base` and every shape of `deltas` hold vertex_count padded to a multiple of
   64 vertices, x y z per vertex, zero in the padding; shape s starts at s·shape_stride floats. Shapes are the
   identity modes first, then the expressions. The kernels add to `base` the listed shapes (`shapes`, in
   increasing index, with their `coefficients`): RigEvaluator lists the nonzero ones only, and starts from the
   neutral plus the identity part, which it keeps while the identity stays (the same partial sum, so the same
   bits as adding every shape to the neutral: a zero coefficient adds +0).
   pose = [R | t] row-major in s0..sb; camera = fx, fy, cx, cy, k1, k2 in s0..s5. */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/projection.h"

/* Vertices per work-item in rig_evaluate (4, 8, 16, 32 or 64). The blend streams 33 MB (ICT) and is
   memory-bound: a work-item reads 3·RIG_VERTICES_PER_ITEM contiguous floats of every shape as vectors of
   up to 16 floats, which the CPU compiler maps onto whole SIMD registers (and a GPU onto wide loads), and
   the longer each contiguous run per shape, the better the hardware prefetchers follow the shape streams. */
#ifndef RIG_VERTICES_PER_ITEM
#define RIG_VERTICES_PER_ITEM 16
#endif
#if RIG_VERTICES_PER_ITEM > 16
#define RIG_WIDTH 16
#else
#define RIG_WIDTH RIG_VERTICES_PER_ITEM
#endif
#define RIG_VECTORS (3 * RIG_VERTICES_PER_ITEM / RIG_WIDTH)

#define RIG_CAT_(a, b) a##b
#define RIG_CAT(a, b) RIG_CAT_(a, b)
#define floatW RIG_CAT(float, RIG_WIDTH)
#define vloadW RIG_CAT(vload, RIG_WIDTH)
#define vstoreW RIG_CAT(vstore, RIG_WIDTH)

inline void rig_store_projection(const float* pose_rows, const float* intrinsics, const float* x, int out,
                                 __global float* camera_positions, __global float* pixels) {
  float x_cam[3], pixel[2];
  fl_to_camera(pose_rows, x, x_cam);
  fl_project(intrinsics, x_cam, pixel);
  camera_positions[3 * out + 0] = x_cam[0];
  camera_positions[3 * out + 1] = x_cam[1];
  camera_positions[3 * out + 2] = x_cam[2];
  pixels[2 * out + 0] = pixel[0];
  pixels[2 * out + 1] = pixel[1];
}

/* One work-item per RIG_VERTICES_PER_ITEM consecutive vertices; rig_positions is padded like `neutral`. */
__kernel void rig_evaluate(__global const float* base, __global const float* deltas, __constant int* shapes,
                           __constant float* coefficients, int shape_count, int shape_stride,
                           int vertex_count, float16 pose, float8 camera,
                           __global float* rig_positions, __global float* camera_positions,
                           __global float* pixels) {
  const int item = get_global_id(0);
  const int first = item * RIG_VERTICES_PER_ITEM;
  if (first >= vertex_count) return;

  const size_t at = (size_t)item * RIG_VECTORS; /* in vectors of RIG_WIDTH floats */
  floatW x[RIG_VECTORS];
#pragma unroll
  for (int k = 0; k < RIG_VECTORS; ++k) x[k] = vloadW(at + k, base);
  for (int s = 0; s < shape_count; ++s) {
    const float c = coefficients[s];
    const __global float* shape = deltas + (size_t)shapes[s] * shape_stride;
#pragma unroll
    for (int k = 0; k < RIG_VECTORS; ++k) x[k] = x[k] + c * vloadW(at + k, shape);
  }

  float flat[3 * RIG_VERTICES_PER_ITEM];
#pragma unroll
  for (int k = 0; k < RIG_VECTORS; ++k) {
    vstoreW(x[k], at + k, rig_positions);
    vstoreW(x[k], k, flat);
  }
  float pose_rows[16], intrinsics[8];
  vstore16(pose, 0, pose_rows);
  vstore8(camera, 0, intrinsics);
  const int count = min(RIG_VERTICES_PER_ITEM, vertex_count - first);
  for (int j = 0; j < count; ++j)
    rig_store_projection(pose_rows, intrinsics, flat + 3 * j, first + j, camera_positions, pixels);
}

/* One work-item per subset entry; outputs are in subset order. Same sums as rig_evaluate, so a vertex
   gets bit-identical positions either way. */
__kernel void rig_evaluate_subset(__global const float* base, __global const float* deltas,
                                  __constant int* shapes, __constant float* coefficients, int shape_count,
                                  int shape_stride,
                                  __global const int* subset, int count, float16 pose, float8 camera,
                                  __global float* rig_positions, __global float* camera_positions,
                                  __global float* pixels) {
  const int i = get_global_id(0);
  if (i >= count) return;
  const size_t v = 3 * (size_t)subset[i];
  float x[3] = {base[v], base[v + 1], base[v + 2]};
  for (int s = 0; s < shape_count; ++s) {
    const float c = coefficients[s];
    const __global float* shape = deltas + (size_t)shapes[s] * shape_stride + v;
    x[0] = x[0] + c * shape[0];
    x[1] = x[1] + c * shape[1];
    x[2] = x[2] + c * shape[2];
  }
  rig_positions[3 * i + 0] = x[0];
  rig_positions[3 * i + 1] = x[1];
  rig_positions[3 * i + 2] = x[2];
  float pose_rows[16], intrinsics[8];
  vstore16(pose, 0, pose_rows);
  vstore8(camera, 0, intrinsics);
  rig_store_projection(pose_rows, intrinsics, x, i, camera_positions, pixels);
}
