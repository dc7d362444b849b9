/* Per vertex that samples read and per geometric column (an expression weight or identity mode) of a frame's
   column table, the exact derivative of the vertex's camera-space normal (shared/normals.h) along the column's
   motion R·(coef_a Δ_a + coef_b Δ_b), in two gathers (never a float scatter):
   1. triangle_normal_derivatives: per listed triangle and column, its cross product (p1 − p0) × (p2 − p0)
      differentiated, so that each triangle's corners are read once per column rather than once per vertex;
   2. vertex_normal_derivatives: per listed vertex and column, the sum over its incident triangles in increasing
      id, as kernels/normals.cl sums them, then the normalisation differentiated at the normal and length that
      kernels/normals.cl kept.
   One work-item per triangle or vertex walks the columns: what does not depend on the column (the corners, their
   positions, the frame) is read once.
   kernels/linearize.cl chains them into the rows (fl_normal_direction). Twin: normal_derivatives_twin, in the
   same order. Output: column-major, vertex_count × 3 floats per column, written for the listed vertices of the
   geometric columns only (the rows the samples read). */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/linearize.h"
#include "shared/normals.h"

__kernel void triangle_normal_derivatives(__global const float* positions, __global const int* triangles,
                                          __global const int* triangle_list, int triangle_count,
                                          __global const float* deltas, int shape_stride,
                                          __global const int* column_table,
                                          __global const float* column_coefficients, int columns,
                                          __constant float* frame_constants, __global float* triangle_derivatives) {
  const int item = get_global_id(0);
  if (item >= triangle_count) return;
  float frame[FL_FRAME_POSE + 12]; /* fl_rotate reads the pose rows only */
  for (int i = 0; i < FL_FRAME_POSE + 12; ++i) frame[i] = frame_constants[i];
  const int t = triangle_list[item];
  int corner[3];
  float p[3][3];
  for (int k = 0; k < 3; ++k) {
    corner[k] = triangles[3 * t + k];
    for (int c = 0; c < 3; ++c) p[k][c] = positions[3 * corner[k] + c];
  }
  for (int column = 0; column < columns; ++column) {
    if (column_table[4 * column] != FL_COLUMN_GEOMETRIC) continue;
    const int shape_a = column_table[4 * column + 2], shape_b = column_table[4 * column + 3];
    const float coef_a = column_coefficients[2 * column], coef_b = column_coefficients[2 * column + 1];
    float d[3][3];
    for (int k = 0; k < 3; ++k) {
      float delta[3];
      fl_shape_delta(deltas, shape_stride, corner[k], shape_a, coef_a, shape_b, coef_b, delta);
      fl_rotate(frame, delta, d[k]);
    }
    float dface[3] = {0.0f, 0.0f, 0.0f};
    normals_add_triangle_derivative(p[0], p[1], p[2], d[0], d[1], d[2], dface);
    __global float* out = triangle_derivatives + ((long)column * triangle_count + item) * 3;
    for (int c = 0; c < 3; ++c) out[c] = dface[c];
  }
}

/* slot: per rig triangle, its index in the triangle list (every triangle incident to a listed vertex has one). */
__kernel void vertex_normal_derivatives(__global const float* normals, __global const float* lengths,
                                        __global const int* offsets, __global const int* incident,
                                        __global const int* slot, int triangle_count,
                                        __global const int* vertex_list, int list_count, int vertex_count,
                                        __global const int* column_table, int columns,
                                        __global const float* triangle_derivatives, __global float* derivatives) {
  const int item = get_global_id(0);
  if (item >= list_count) return;
  const int v = vertex_list[item];
  const float length = lengths[v];
  const float normal[3] = {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]};
  for (int column = 0; column < columns; ++column) {
    if (column_table[4 * column] != FL_COLUMN_GEOMETRIC) continue;
    float dsum[3] = {0.0f, 0.0f, 0.0f};
    __global const float* dfaces = triangle_derivatives + (long)column * triangle_count * 3;
    for (int r = offsets[v]; r < offsets[v + 1]; ++r) {
      __global const float* dface = dfaces + 3 * (long)slot[incident[r]];
      for (int c = 0; c < 3; ++c) dsum[c] = dsum[c] + dface[c];
    }
    float dn[3];
    normals_normalise_derivative(normal, length, dsum, dn);
    __global float* out = derivatives + ((long)column * vertex_count + v) * 3;
    out[0] = dn[0];
    out[1] = dn[1];
    out[2] = dn[2];
  }
}
