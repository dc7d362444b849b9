/* Per vertex that samples read and per geometric column (an expression weight or identity mode) of a frame's
   column table, the vertex's camera-space motion R·(coef_a Δ_a + coef_b Δ_b) along the column and the exact
   derivative of its camera-space normal (shared/normals.h), in three gathers (never a float scatter):
   1. vertex_motions: per corner of the listed triangles, its motion;
   2. triangle_normal_derivatives: per listed triangle, its cross product (p1 − p0) × (p2 − p0) differentiated
      along its corners' motions;
   3. vertex_normal_derivatives: per listed vertex, the sum over its incident triangles in increasing id, as
      kernels/normals.cl sums them, then the normalisation differentiated at the normal and length that
      kernels/normals.cl kept.
   One work-item per corner, triangle or vertex walks the columns, FL_LANES at a time in 2 and 3 (shared/lanes.h):
   what does not depend on the column (the corners, their positions, the normal) is read once.
   Output: shared/linearize.h's column table (fl_column_entry), 0 in the columns that are not geometric; its
   motion runs are written for the corners of the listed triangles, its normal runs for the listed vertices (the
   rows the samples read). kernels/linearize.cl chains it into the rows (fl_column_directions). Twin:
   normal_derivatives_twin, in the same order. */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/lanes.h"
#include "shared/linearize.h"
#include "shared/normals.h"

NORMALS_DEFINE_DERIVATIVES(_lanes, fl_lanes)

__kernel void vertex_motions(__global const int* corner_list, int corner_count, __global const float* deltas,
                             int shapes, __global const int* column_table, __global const float* column_coefficients,
                             int columns, __constant float* frame_constants, __global float* table) {
  const int item = get_global_id(0);
  if (item >= corner_count) return;
  float frame[FL_FRAME_POSE + 12]; /* fl_rotate reads the pose rows only */
  for (int i = 0; i < FL_FRAME_POSE + 12; ++i) frame[i] = frame_constants[i];
  const int v = corner_list[item];
  const int stride = fl_column_stride(columns);
  for (int column = 0; column < stride; ++column) {
    float motion[3] = {0.0f, 0.0f, 0.0f};
    if (column < columns && column_table[4 * column] == FL_COLUMN_GEOMETRIC) {
      float delta[3];
      fl_shape_delta(deltas, shapes, v, column_table[4 * column + 2], column_coefficients[2 * column],
                     column_table[4 * column + 3], column_coefficients[2 * column + 1], delta);
      fl_rotate(frame, delta, motion);
    }
    for (int c = 0; c < 3; ++c) table[fl_column_entry(v, c, column, stride)] = motion[c];
  }
}

/* triangle_derivatives: per listed triangle 3 runs of the table's stride, like the table's. */
__kernel void triangle_normal_derivatives(__global const float* positions, __global const int* triangles,
                                          __global const int* triangle_list, int triangle_count, int columns,
                                          __global const float* table, __global float* triangle_derivatives) {
  const int item = get_global_id(0);
  if (item >= triangle_count) return;
  const int t = triangle_list[item];
  const int stride = fl_column_stride(columns);
  int corner[3];
  float p[3][3];
  for (int k = 0; k < 3; ++k) {
    corner[k] = triangles[3 * t + k];
    for (int c = 0; c < 3; ++c) p[k][c] = positions[3 * corner[k] + c];
  }
  for (int column = 0; column < stride; column += FL_LANES) {
    fl_lanes d[3][3], dface[3] = {0.0f, 0.0f, 0.0f};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) d[k][c] = FL_LANES_LOAD(table + fl_column_entry(corner[k], c, column, stride));
    normals_add_triangle_derivative_lanes(p[0], p[1], p[2], d[0], d[1], d[2], dface);
    for (int c = 0; c < 3; ++c)
      FL_LANES_STORE(dface[c], triangle_derivatives + ((long)item * 3 + c) * stride + column);
  }
}

/* slot: per rig triangle, its index in the triangle list (every triangle incident to a listed vertex has one). */
__kernel void vertex_normal_derivatives(__global const float* normals, __global const float* lengths,
                                        __global const int* offsets, __global const int* incident,
                                        __global const int* slot, __global const int* vertex_list, int list_count,
                                        int columns, __global const float* triangle_derivatives,
                                        __global float* table) {
  const int item = get_global_id(0);
  if (item >= list_count) return;
  const int v = vertex_list[item];
  const int stride = fl_column_stride(columns);
  const float length = lengths[v];
  const float normal[3] = {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]};
  for (int column = 0; column < stride; column += FL_LANES) {
    fl_lanes dsum[3] = {0.0f, 0.0f, 0.0f}, dn[3];
    for (int r = offsets[v]; r < offsets[v + 1]; ++r) {
      __global const float* dface = triangle_derivatives + (long)slot[incident[r]] * 3 * stride + column;
      for (int c = 0; c < 3; ++c) dsum[c] = dsum[c] + FL_LANES_LOAD(dface + (long)c * stride);
    }
    normals_normalise_derivative_lanes(normal, length, dsum, dn);
    for (int c = 0; c < 3; ++c) FL_LANES_STORE(dn[c], table + fl_column_entry(v, 3 + c, column, stride));
  }
}
