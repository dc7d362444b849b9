/* Linearisation of a device loss term on one frame (DESIGN.md §6): per surface sample the term's residuals and
   their Jacobian rows over the frame's active columns, reduced on the device into work-group partials of JᵀWJ
   (upper triangle) and JᵀWr, so that no per-pixel Jacobian leaves the device. Twin: linearize_twin in
   engine/src/solve/linearize.cpp, which shares shared/linearize.h.

   A work-group owns `samples_per_group` consecutive samples and walks them in chunks of FL_CHUNK:
   1. one work-item per sample evaluates it (shared/linearize.h, then the plugin's per-sample function) and writes
      the parts of its rows that every column shares (position, normal and rotation derivatives, light
      derivatives) to local memory, scaled by √(λ·w) with w the IRLS weight at this linearisation;
   2. the work-group fills the chunk's rows: per (sample, run of FL_LANES columns) the geometric part, from the
      three vertices' motions and normal derivatives in kernels/normal_derivatives.cl's table (0 in the other
      columns); then per (sample, column) the columns that are not geometric and the residual;
   3. each work-item adds the chunk's rows into the tiles of JᵀWJ it owns: tile e = lid + k·FL_GROUP_SIZE of the
      host's table, FL_TILE_ROWS consecutive rows i0.. by FL_LANES consecutive columns j0.. of the matrix
      [J | r]ᵀ[J | r], whose column FL_COLUMNS is the residual, so that JᵀWr is the tiles' last column. Per row of
      the chunk a tile reads FL_TILE_ROWS values rows[row][i] and one run of FL_LANES values rows[row][j] and
      does FL_TILE_ROWS × FL_LANES fused multiply-adds: FL_LANES 8 is one float8, a CPU's vector, for which the
      values of i are broadcasts; FL_LANES 1 puts consecutive j on consecutive work-items, a GPU's local memory
      banks, with i the same across them (shared/lanes.h). Each entry is one sum over the group's rows in order,
      whatever the tile, so the result does not depend on the tile's shape.
   The partials are float sums over at most samples_per_group samples in a fixed order; the host combines them in
   double in group order, so a device and work size give the same result on every run.

   Built per term and column count with -D FL_COLUMNS, FL_GROUP_SIZE, FL_CHUNK, FL_TILE_ROWS, FL_LANES,
   FL_TILES, FL_TILES_PER_ITEM, FL_ROW_STRIDE and FACELAB_LOSS_SAMPLE (the plugin's <name>_sample), whose source the
   host puts at the marker below; FL_PARTS (KernelParts in facelab/linearize.h) 0 for the solve, or for
   bench/solve 1 (steps 1 and 2 alone) or 2 (step 3 alone, on rows of constants). */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/lanes.h"
#include "shared/linearize.h"

/* FACELAB_LOSS_FUNCTION */

#define FL_ROWS (FL_CHUNK * FACELAB_SAMPLE_MAX_RESIDUALS)
#define FL_COLUMN_STRIDE ((FL_COLUMNS + FL_COLUMN_BLOCK - 1) / FL_COLUMN_BLOCK * FL_COLUMN_BLOCK)
#define FL_BLOCKS (FL_COLUMN_STRIDE / FL_LANES)
#define FL_ENTRIES ((FL_COLUMNS * (FL_COLUMNS + 1)) / 2)
#ifndef FL_PARTS
#define FL_PARTS 0
#endif
/* The rows hold the columns, then the residual (column FL_COLUMNS), then zeros up to FL_ROW_STRIDE, where the
   tiles and the fill's runs at the edge reach. */

/* Evaluates sample `s` and writes its residuals (scaled by √(λw)) and row headers for rows row0.. of the chunk;
   rows beyond the term's residual count, and every row of a sample that is not usable (behind the camera, a
   non-finite plate value or residual), are zero. Returns λ·Σρ(r) and the number of residuals through cost[2]. */
inline void linearize_sample(int s, __global const int* sample_triangles, __global const float* sample_barycentrics,
                             __global const float* sample_key_visibility, __global const int* triangles, __global const float* camera_positions,
                             __global const float* normals, __global const float* albedo, const float* frame,
                             const float* light, __constant float* params, __global const float* plate,
                             const int* window, int robust_kind, float robust_scale, float term_weight,
                             __local float* residual, __local float (*g)[3], __local float (*normal_rows)[3],
                             __local float (*rotation)[3], __local float (*light_rows)[FACELAB_SAMPLE_LIGHT],
                             __local float* specular_rows, __local float (*key_rows)[FL_KEY_COLUMNS],
                             __local int* vertices,
                             __local float* barycentric, __global float* sample_albedo, float* cost) {
  const int t = sample_triangles[s];
  int v[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
  const float b1 = sample_barycentrics[2 * s], b2 = sample_barycentrics[2 * s + 1];
  float w[3];
  fl_barycentric_weights(b1, b2, w);
  for (int i = 0; i < 3; ++i) {
    vertices[i] = v[i];
    barycentric[i] = w[i];
  }
  facelab_sample sample;
  facelab_sample_derivatives d;
  float r[FACELAB_SAMPLE_MAX_RESIDUALS];
  int count = 0;
  fl_clear_appended_derivatives(&d);
  if (fl_sample_setup(camera_positions, normals, albedo, v, b1, b2, sample_key_visibility[s], frame, plate, window,
                      light, &sample))
    count = FACELAB_LOSS_SAMPLE(&sample, params, r, &d);
  int usable = count > 0 && count <= FACELAB_SAMPLE_MAX_RESIDUALS;
  for (int m = 0; m < count && usable; ++m) usable = FL_ISFINITE(r[m]);
  float albedo_gradient[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  cost[0] = 0.0f;
  cost[1] = 0.0f;
  for (int m = 0; m < FACELAB_SAMPLE_MAX_RESIDUALS; ++m) {
    float scale = 0.0f;
    if (usable && m < count) {
      const float irls = fl_robust_weight(robust_kind, robust_scale, r[m]);
      scale = sqrt(term_weight * irls);
      cost[0] += term_weight * fl_robust_cost(robust_kind, robust_scale, r[m]);
      cost[1] += 1.0f;
      for (int c = 0; c < 3; ++c) {
        albedo_gradient[c] += (term_weight * irls) * (r[m] * d.d_albedo[m][c]);
        albedo_gradient[3 + c] += (term_weight * irls) * (d.d_albedo[m][c] * d.d_albedo[m][c]);
      }
    }
    float gm[3] = {0.0f, 0.0f, 0.0f}, rm[3] = {0.0f, 0.0f, 0.0f}, hm[3] = {0.0f, 0.0f, 0.0f};
    if (scale > 0.0f) {
      fl_row_header(&sample, &d, m, frame, gm, rm);
      fl_normal_chain(normals, v, w, sample.n, d.d_n[m], hm);
    }
    residual[m] = scale > 0.0f ? scale * r[m] : 0.0f;
    for (int c = 0; c < 3; ++c) {
      g[m][c] = scale * gm[c];
      normal_rows[m][c] = scale * hm[c];
      rotation[m][c] = scale * rm[c];
    }
    for (int k = 0; k < FACELAB_SAMPLE_LIGHT; ++k) light_rows[m][k] = scale > 0.0f ? scale * d.d_light[m][k] : 0.0f;
    specular_rows[m] = scale > 0.0f ? scale * d.d_specular[m] : 0.0f;
    float key_row[FL_KEY_COLUMNS] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    if (scale > 0.0f) fl_key_row(&d, m, frame, key_row);
    for (int k = 0; k < FL_KEY_COLUMNS; ++k) key_rows[m][k] = scale * key_row[k];
  }
  for (int c = 0; c < 6; ++c) sample_albedo[6 * s + c] = albedo_gradient[c];
}

__kernel __attribute__((reqd_work_group_size(FL_GROUP_SIZE, 1, 1))) void linearize(
    __global const int* sample_triangles, __global const float* sample_barycentrics,
    __global const float* sample_key_visibility, int sample_count, int samples_per_group, __global const int* triangles, __global const float* camera_positions,
    __global const float* normals, __global const float* albedo, __global const float* column_derivatives,
    __global const int* column_table, __global const int* geometric_blocks, __global const int* tile_table,
    __constant float* frame_constants,
    __constant float* light_coefficients, __constant float* params, __global const float* plate, int4 plate_window,
    int robust_kind, float robust_scale, float term_weight, __global float* partial_hessian,
    __global float* partial_gradient, __global float* partial_cost, __global float* sample_albedo) {
  __local float rows[FL_ROWS][FL_ROW_STRIDE];
  __local float residual[FL_ROWS];
  __local float g[FL_ROWS][3];
  __local float normal_rows[FL_ROWS][3];
  __local float rotation[FL_ROWS][3];
  __local float light_rows[FL_ROWS][FACELAB_SAMPLE_LIGHT];
  __local float specular_rows[FL_ROWS];
  __local float key_rows[FL_ROWS][FL_KEY_COLUMNS];
  __local int vertices[FL_CHUNK][3];
  __local float barycentric[FL_CHUNK][3];
  __local float chunk_cost[FL_CHUNK][2];

  const int lid = get_local_id(0);
  const int group = get_group_id(0);
  const int first = group * samples_per_group;
  const int end = min(first + samples_per_group, sample_count);

  float frame[FL_FRAME_FLOATS], light[FACELAB_SAMPLE_LIGHT];
  for (int i = 0; i < FL_FRAME_FLOATS; ++i) frame[i] = frame_constants[i];
  for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) light[i] = light_coefficients[i];
  const int window[4] = {plate_window.s0, plate_window.s1, plate_window.s2, plate_window.s3};

  fl_lanes sums[FL_TILES_PER_ITEM][FL_TILE_ROWS];
  for (int k = 0; k < FL_TILES_PER_ITEM; ++k)
    for (int a = 0; a < FL_TILE_ROWS; ++a) sums[k][a] = 0.0f;
#define FL_PAD (FL_ROW_STRIDE - FL_COLUMNS - 1)
#if FL_PAD > 0
  for (int item = lid; item < FL_ROWS * FL_PAD; item += FL_GROUP_SIZE)
    rows[item / FL_PAD][FL_COLUMNS + 1 + item % FL_PAD] = 0.0f;
#endif
  float cost = 0.0f, residual_count = 0.0f;
#if FL_PARTS == 2
  for (int item = lid; item < FL_ROWS * (FL_COLUMNS + 1); item += FL_GROUP_SIZE)
    rows[item / (FL_COLUMNS + 1)][item % (FL_COLUMNS + 1)] = 1.0f / (1 + item % 7);
  if (lid < FL_CHUNK) chunk_cost[lid][0] = chunk_cost[lid][1] = 0.0f; /* no samples: no cost */
  barrier(CLK_LOCAL_MEM_FENCE);
#endif

  for (int chunk = first; chunk < end; chunk += FL_CHUNK) {
#if FL_PARTS != 2
    if (lid < FL_CHUNK) {
      const int s = chunk + lid;
      const int row0 = FACELAB_SAMPLE_MAX_RESIDUALS * lid;
      float sample_cost[2] = {0.0f, 0.0f};
      if (s < end) {
        linearize_sample(s, sample_triangles, sample_barycentrics, sample_key_visibility, triangles,
                         camera_positions, normals, albedo, frame, light, params, plate, window, robust_kind,
                         robust_scale, term_weight, residual + row0, g + row0, normal_rows + row0, rotation + row0,
                         light_rows + row0, specular_rows + row0, key_rows + row0,
                         vertices[lid], barycentric[lid], sample_albedo, sample_cost);
      } else {
        for (int m = 0; m < FACELAB_SAMPLE_MAX_RESIDUALS; ++m) {
          residual[row0 + m] = 0.0f;
          for (int c = 0; c < 3; ++c) {
            g[row0 + m][c] = 0.0f;
            normal_rows[row0 + m][c] = 0.0f;
            rotation[row0 + m][c] = 0.0f;
          }
          for (int k = 0; k < FACELAB_SAMPLE_LIGHT; ++k) light_rows[row0 + m][k] = 0.0f;
          specular_rows[row0 + m] = 0.0f;
          for (int k = 0; k < FL_KEY_COLUMNS; ++k) key_rows[row0 + m][k] = 0.0f;
        }
        for (int i = 0; i < 3; ++i) {
          vertices[lid][i] = -1; /* no sample: the fill writes zeros */
          barycentric[lid][i] = 0.0f;
        }
      }
      chunk_cost[lid][0] = sample_cost[0];
      chunk_cost[lid][1] = sample_cost[1];
    }
    barrier(CLK_LOCAL_MEM_FENCE);

    /* The geometric part of every column, FL_LANES columns at a time: 0 where a column is not geometric; a block
       of columns without a geometric one is left to the next pass. */
    for (int item = lid; item < FL_CHUNK * FL_BLOCKS; item += FL_GROUP_SIZE) {
      const int sc = item / FL_BLOCKS;
      const int column0 = (item - sc * FL_BLOCKS) * FL_LANES;
      if (!geometric_blocks[column0 / FL_COLUMN_BLOCK]) continue; /* all its columns are the next pass's */
      const int v[3] = {vertices[sc][0], vertices[sc][1], vertices[sc][2]};
      const float w[3] = {barycentric[sc][0], barycentric[sc][1], barycentric[sc][2]};
      fl_lanes direction[6];
      for (int c = 0; c < 6; ++c) {
        direction[c] = 0.0f;
        if (v[0] >= 0)
          direction[c] =
              (w[0] * FL_LANES_LOAD(column_derivatives + fl_column_entry(v[0], c, column0, FL_COLUMN_STRIDE)) +
               w[1] * FL_LANES_LOAD(column_derivatives + fl_column_entry(v[1], c, column0, FL_COLUMN_STRIDE))) +
              w[2] * FL_LANES_LOAD(column_derivatives + fl_column_entry(v[2], c, column0, FL_COLUMN_STRIDE));
      }
      for (int m = 0; m < FACELAB_SAMPLE_MAX_RESIDUALS; ++m) {
        const int row = FACELAB_SAMPLE_MAX_RESIDUALS * sc + m;
        const fl_lanes value =
            ((g[row][0] * direction[0] + g[row][1] * direction[1]) + g[row][2] * direction[2]) +
            ((normal_rows[row][0] * direction[3] + normal_rows[row][1] * direction[4]) +
             normal_rows[row][2] * direction[5]);
        FL_LANES_STORE(value, &rows[row][column0]);
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);

    /* The columns that are not geometric, and the residual (column FL_COLUMNS), one at a time. */
    for (int item = lid; item < FL_CHUNK * (FL_COLUMNS + 1); item += FL_GROUP_SIZE) {
      const int sc = item / (FL_COLUMNS + 1);
      const int column = item - sc * (FL_COLUMNS + 1);
      const int kind = column < FL_COLUMNS ? column_table[4 * column] : -1;
      if (kind == FL_COLUMN_GEOMETRIC) continue;
      const int index = column < FL_COLUMNS ? column_table[4 * column + 1] : 0;
      for (int m = 0; m < FACELAB_SAMPLE_MAX_RESIDUALS; ++m) {
        const int row = FACELAB_SAMPLE_MAX_RESIDUALS * sc + m;
        float value;
        if (kind == FL_COLUMN_ROTATION)
          value = rotation[row][index];
        else if (kind == FL_COLUMN_TRANSLATION)
          value = g[row][index];
        else if (kind == FL_COLUMN_LIGHT)
          value = light_rows[row][index];
        else if (kind == FL_COLUMN_SPECULAR)
          value = specular_rows[row];
        else if (kind == FL_COLUMN_KEY)
          value = key_rows[row][index];
        else
          value = residual[row];
        rows[row][column] = value;
      }
    }
    barrier(CLK_LOCAL_MEM_FENCE);
#endif

#if FL_PARTS == 1
    /* One read of the rows per work-item keeps the fill from being optimised away. */
    sums[0][0] += rows[lid % FL_ROWS][lid % (FL_COLUMNS + 1)];
#else

    for (int k = 0; k < FL_TILES_PER_ITEM; ++k) {
      const int e = lid + k * FL_GROUP_SIZE;
      if (e < FL_TILES) {
        const int i0 = tile_table[2 * e], j0 = tile_table[2 * e + 1];
        /* Unrolled over the tile's rows, so that its sums stay in registers across the chunk's rows. */
        fl_lanes sum[FL_TILE_ROWS];
#pragma unroll
        for (int a = 0; a < FL_TILE_ROWS; ++a) sum[a] = sums[k][a];
        for (int row = 0; row < FL_ROWS; ++row) {
          const fl_lanes b = FL_LANES_LOAD(&rows[row][j0]);
#pragma unroll
          for (int a = 0; a < FL_TILE_ROWS; ++a) sum[a] = fma((fl_lanes)rows[row][i0 + a], b, sum[a]);
        }
#pragma unroll
        for (int a = 0; a < FL_TILE_ROWS; ++a) sums[k][a] = sum[a];
      }
    }
#endif
    if (lid == 0)
      for (int i = 0; i < FL_CHUNK; ++i) {
        cost = cost + chunk_cost[i][0];
        residual_count = residual_count + chunk_cost[i][1];
      }
    barrier(CLK_LOCAL_MEM_FENCE);
  }

  for (int k = 0; k < FL_TILES_PER_ITEM; ++k) {
    const int e = lid + k * FL_GROUP_SIZE;
    if (e < FL_TILES) {
      const int i0 = tile_table[2 * e], j0 = tile_table[2 * e + 1];
      for (int a = 0; a < FL_TILE_ROWS; ++a) {
        const int i = i0 + a;
        float entries[FL_LANES];
        FL_LANES_STORE(sums[k][a], entries);
        /* Entry (i, j) of the row-major upper triangle: the rows before i hold i·P − i(i−1)/2 entries. */
        const int row_start = i * FL_COLUMNS - (i * (i - 1)) / 2 - i;
        for (int t = 0; t < FL_LANES && i < FL_COLUMNS; ++t) {
          const int j = j0 + t;
          if (j >= i && j < FL_COLUMNS) partial_hessian[(long)group * FL_ENTRIES + row_start + j] = entries[t];
          if (j == FL_COLUMNS) partial_gradient[(long)group * FL_COLUMNS + i] = entries[t];
        }
      }
    }
  }
  if (lid == 0) {
    partial_cost[2 * group] = cost;
    partial_cost[2 * group + 1] = residual_count;
  }
}

/* The cost alone at the frozen samples: λ·Σρ(r) and the residual count per work-group, summed in local memory
   in a fixed tree order. Steps are accepted on it (DESIGN.md §6). */
__kernel __attribute__((reqd_work_group_size(FL_GROUP_SIZE, 1, 1))) void evaluate_cost(
    __global const int* sample_triangles, __global const float* sample_barycentrics,
    __global const float* sample_key_visibility, int sample_count, __global const int* triangles,
    __global const float* camera_positions, __global const float* normals,
    __global const float* albedo, __constant float* frame_constants, __constant float* light_coefficients,
    __constant float* params, __global const float* plate, int4 plate_window, int robust_kind, float robust_scale,
    float term_weight, __global float* partial_cost) {
  __local float sums[FL_GROUP_SIZE][2];
  const int lid = get_local_id(0);
  const int s = get_global_id(0);
  float cost = 0.0f, count = 0.0f;
  if (s < sample_count) {
    float frame[FL_FRAME_FLOATS], light[FACELAB_SAMPLE_LIGHT];
    for (int i = 0; i < FL_FRAME_FLOATS; ++i) frame[i] = frame_constants[i];
    for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) light[i] = light_coefficients[i];
    const int window[4] = {plate_window.s0, plate_window.s1, plate_window.s2, plate_window.s3};
    const int t = sample_triangles[s];
    int v[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
    facelab_sample sample;
    facelab_sample_derivatives d;
    float r[FACELAB_SAMPLE_MAX_RESIDUALS];
    int n = 0;
    fl_clear_appended_derivatives(&d);
    if (fl_sample_setup(camera_positions, normals, albedo, v, sample_barycentrics[2 * s],
                        sample_barycentrics[2 * s + 1], sample_key_visibility[s], frame, plate, window, light,
                        &sample))
      n = FACELAB_LOSS_SAMPLE(&sample, params, r, &d);
    int usable = n > 0 && n <= FACELAB_SAMPLE_MAX_RESIDUALS;
    for (int m = 0; m < n && usable; ++m) usable = FL_ISFINITE(r[m]);
    for (int m = 0; m < n && usable; ++m) {
      cost += term_weight * fl_robust_cost(robust_kind, robust_scale, r[m]);
      count += 1.0f;
    }
  }
  sums[lid][0] = cost;
  sums[lid][1] = count;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int step = FL_GROUP_SIZE / 2; step > 0; step /= 2) {
    if (lid < step) {
      sums[lid][0] += sums[lid + step][0];
      sums[lid][1] += sums[lid + step][1];
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0) {
    partial_cost[2 * get_group_id(0)] = sums[0][0];
    partial_cost[2 * get_group_id(0) + 1] = sums[0][1];
  }
}

/* Per vertex, the gathered albedo gradient of the term and a diagonal majorizer of its Gauss-Newton matrix (3 + 3
   floats) from the samples' (sample_albedo: Σ λw r ∂r/∂a_c, Σ λw (∂r/∂a_c)²), over a vertex→(sample, corner) list
   in increasing order: a gather, never a float scatter. A sample's albedo is Σ_i w_i a_i with Σ_i w_i = 1, so the
   row sums Σ_s w_j (∂r/∂a)² bound the coupled matrix from above: a step a −= g / h never raises the cost. */
__kernel void albedo_gather(__global const int* offsets, __global const int* entries, int vertex_count,
                            __global const float* sample_barycentrics, __global const float* sample_albedo,
                            __global float* vertex_albedo) {
  const int v = get_global_id(0);
  if (v >= vertex_count) return;
  float sum[6] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  for (int e = offsets[v]; e < offsets[v + 1]; ++e) {
    const int s = entries[e] >> 2, corner = entries[e] & 3;
    float w[3];
    fl_barycentric_weights(sample_barycentrics[2 * s], sample_barycentrics[2 * s + 1], w);
    for (int c = 0; c < 3; ++c) {
      sum[c] = sum[c] + w[corner] * sample_albedo[6 * s + c];
      sum[3 + c] = sum[3 + c] + w[corner] * sample_albedo[6 * s + 3 + c];
    }
  }
  for (int c = 0; c < 6; ++c) vertex_albedo[6 * v + c] = sum[c];
}
