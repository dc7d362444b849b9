/* Per vertex that samples read and per geometric column (an expression weight or identity mode) of a frame's
   column table, the vertex's camera-space motion R·(coef_a Δ_a + coef_b Δ_b) along the column and the exact
   derivative of its camera-space normal (shared/normals.h), in two gathers (never a float scatter):
   1. vertex_motions: per corner of the triangles incident to the listed vertices, its motion;
   2. vertex_normal_derivatives: per listed vertex, the sum over its incident triangles in increasing id, as
      kernels/normals.cl sums them, of their cross products (p1 − p0) × (p2 − p0) differentiated along their
      corners' motions, then the normalisation differentiated at the normal and length that kernels/normals.cl
      kept.
   One work-item per vertex walks the columns, FL_LANES at a time in 2 (shared/lanes.h): what does not depend
   on the column (the corners, their positions, the normal) is the same across the lanes.
   Output: shared/linearize.h's column table (fl_column_entry), 0 in the columns that are not geometric; its
   motion runs are written for the corners, its normal runs for the listed vertices (the rows the samples
   read), in the blocks of columns that hold a geometric one (ColumnTable::geometric_blocks; the others are
   never read). kernels/linearize.cl chains it into the rows (fl_column_directions). Twin:
   normal_derivatives_twin, in the same order. */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/lanes.h"
#include "shared/linearize.h"
#include "shared/normals.h"

NORMALS_DEFINE_DERIVATIVES(_lanes, fl_lanes)

__kernel void vertex_motions(__global const int* corner_list, int corner_count, __global const float* deltas,
                             int shapes, __global const int* column_table, __global const float* column_coefficients,
                             __global const int* geometric_blocks, int columns, __constant float* frame_constants,
                             __global float* table) {
  const int item = get_global_id(0);
  if (item >= corner_count) return;
  float frame[FL_FRAME_POSE + 12]; /* fl_rotate reads the pose rows only */
  for (int i = 0; i < FL_FRAME_POSE + 12; ++i) frame[i] = frame_constants[i];
  const int v = corner_list[item];
  const int stride = fl_column_stride(columns);
  for (int column = 0; column < stride; ++column) {
    if (!geometric_blocks[column / FL_COLUMN_BLOCK]) continue;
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

/* Per listed vertex, the sum over its incident triangles (increasing id) of their cross products differentiated
   along their corners' motions, then the normalisation differentiated. A triangle is differentiated once for
   each of its listed corners: recomputing it costs less than writing a per-triangle table and reading it back. */
__kernel void vertex_normal_derivatives(__global const float* positions, __global const int* triangles,
                                        __global const float* normals, __global const float* lengths,
                                        __global const int* offsets, __global const int* incident,
                                        __global const int* vertex_list, int list_count,
                                        __global const int* geometric_blocks, int columns, __global float* table) {
  const int item = get_global_id(0);
  if (item >= list_count) return;
  const int v = vertex_list[item];
  const int stride = fl_column_stride(columns);
  const float length = lengths[v];
  const float normal[3] = {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]};
  for (int column = 0; column < stride; column += FL_LANES) {
    if (!geometric_blocks[column / FL_COLUMN_BLOCK]) continue;
    fl_lanes dsum[3] = {0.0f, 0.0f, 0.0f}, dn[3];
    for (int r = offsets[v]; r < offsets[v + 1]; ++r) {
      const int t = incident[r];
      float p[3][3];
      fl_lanes d[3][3];
      for (int k = 0; k < 3; ++k) {
        const int corner = triangles[3 * t + k];
        for (int c = 0; c < 3; ++c) {
          p[k][c] = positions[3 * corner + c];
          d[k][c] = FL_LANES_LOAD(table + fl_column_entry(corner, c, column, stride));
        }
      }
      normals_add_triangle_derivative_lanes(p[0], p[1], p[2], d[0], d[1], d[2], dsum);
    }
    normals_normalise_derivative_lanes(normal, length, dsum, dn);
    for (int c = 0; c < 3; ++c) FL_LANES_STORE(dn[c], table + fl_column_entry(v, 3 + c, column, stride));
  }
}
