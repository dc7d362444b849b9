/* Per-vertex normals (DESIGN.md §5): one work-item per vertex gathers its incident triangles from the
   compressed rows (offsets, incident), in increasing triangle id, through shared/normals.h, which
   compute_normals_twin shares. A gather, never a scatter: PoCL has no float atomics, and a CAS-loop add
   would make the sum depend on scheduling. The sums' lengths are kept for kernels/normal_derivatives.cl. */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/normals.h"

__kernel void vertex_normals(__global const float* positions, __global const int* triangles,
                             __global const int* offsets, __global const int* incident, int vertex_count,
                             __global float* normals, __global float* lengths) {
  const int v = get_global_id(0);
  if (v >= vertex_count) return;
  float sum[3] = {0.0f, 0.0f, 0.0f};
  for (int r = offsets[v]; r < offsets[v + 1]; ++r) {
    const int t = incident[r];
    float p[3][3];
    for (int k = 0; k < 3; ++k) {
      const int u = triangles[3 * t + k];
      for (int c = 0; c < 3; ++c) p[k][c] = positions[3 * u + c];
    }
    normals_add_triangle(p[0], p[1], p[2], sum);
  }
  float n[3];
  lengths[v] = normals_normalise(sum, n);
  normals[3 * v + 0] = n[0];
  normals[3 * v + 1] = n[1];
  normals[3 * v + 2] = n[2];
}
