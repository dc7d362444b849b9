/* Visibility-buffer rasterisation (DESIGN.md §5) in two passes over a region of interest:
   raster_cover, one work-item per listed triangle, min-combines the key (bits(z) << 32 | triangle id) of every
   pixel centre it covers into `keys` (cleared to RASTER_EMPTY_KEY by the host) and keeps the triangle's setup
   in `setups` (indexed by triangle id); raster_resolve, one work-item per pixel, recomputes the winner's
   depth and barycentrics from that setup. Coverage, depth and
   barycentrics come from shared/raster.h, which rasterise_twin shares, so ids match exactly.

   Why 64-bit atomic min and not tile binning: the key order is exactly the (z, id) order, so the result does
   not depend on scheduling, and the whole raster is one fill, one pass over triangles and one over pixels.
   Binning needs a per-tile list pass, a prefix sum and a per-tile loop in id order; on the face region
   (18.5k triangles of a few pixels each) a triangle touches one or two tiles, so binning adds passes where
   contention is already low. bench/render measures atom_min against the CAS loop (within noise of each
   other on PoCL); a binning variant was not built, so that half of the choice is argued, not measured.

   Without cl_khr_int64_extended_atomics the host builds with -DRASTER_CAS_MIN: the same minimum through an
   atom_cmpxchg loop on cl_khr_int64_base_atomics (DESIGN.md §9). Positions are read with the buffer
   capacities, so an id or vertex index out of range is skipped rather than read out of bounds. */
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#ifndef RASTER_CAS_MIN
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable
#endif

#include "shared/raster.h"

inline int raster_load(__global const float* positions, int vertex_capacity, __global const int* triangles,
                       int triangle_capacity, int id, float4 camera, int4 region, RasterTriangle* t) {
  if (id < 0 || id >= triangle_capacity) return 0;
  float p[3][3];
  for (int k = 0; k < 3; ++k) {
    const int v = triangles[3 * id + k];
    if (v < 0 || v >= vertex_capacity) return 0;
    for (int c = 0; c < 3; ++c) p[k][c] = positions[3 * v + c];
  }
  float intrinsics[4];
  int bounds[4];
  vstore4(camera, 0, intrinsics);
  vstore4(region, 0, bounds);
  return raster_setup(p[0], p[1], p[2], intrinsics, bounds, t);
}

/* The plain read first skips the atomic for pixels already held by a nearer triangle: keys only decrease,
   so a stale value is never below the current one and the skip is exact. */
inline void raster_min(volatile __global ulong* key, ulong candidate) {
#ifdef RASTER_CAS_MIN
  ulong seen = *key;
  while (candidate < seen) {
    const ulong before = atom_cmpxchg(key, seen, candidate);
    if (before == seen) break;
    seen = before;
  }
#else
  if (candidate < *key) atom_min(key, candidate);
#endif
}

__kernel void raster_cover(__global const float* positions, int vertex_capacity,
                           __global const int* triangles, int triangle_capacity,
                           __global const int* triangle_ids, int count, float4 camera, int4 region,
                           volatile __global ulong* keys, __global RasterTriangle* setups) {
  const int k = get_global_id(0);
  if (k >= count) return;
  const int id = triangle_ids[k];
  RasterTriangle t;
  if (!raster_load(positions, vertex_capacity, triangles, triangle_capacity, id, camera, region, &t)) return;
  setups[id] = t;

  const int width = region.z - region.x;
  raster_i64 row[3];
  raster_edges_at(&t, t.x_first, t.y_first, row);
  for (int j = t.y_first; j <= t.y_last; ++j) {
    raster_i64 e[3] = {row[0], row[1], row[2]};
    const size_t line = (size_t)(j - region.y) * width - region.x;
    for (int i = t.x_first; i <= t.x_last; ++i) {
      if (raster_inside(&t, e)) raster_min(keys + line + i, raster_depth_key(raster_depth(&t, e), id));
      for (int c = 0; c < 3; ++c) e[c] += t.step_x[c];
    }
    for (int c = 0; c < 3; ++c) row[c] += t.step_y[c];
  }
}

/* One work-item per pixel of the region, row by row (the global size may be padded beyond it). */
__kernel void raster_resolve(__global const RasterTriangle* setups, int4 region, __global const ulong* keys,
                             __global int* pixel_triangle, __global float* pixel_barycentrics,
                             __global float* pixel_depth) {
  const size_t at = get_global_id(0);
  const int width = region.z - region.x;
  if (at >= (size_t)width * (region.w - region.y)) return;
  const int i = (int)(at % width), j = (int)(at / width);
  const ulong key = keys[at];
  int id = -1;
  float z = 0.0f, b[2] = {0.0f, 0.0f};
  if (key != RASTER_EMPTY_KEY) {
    id = (int)(uint)key;
    const RasterTriangle t = setups[id];
    raster_i64 e[3];
    raster_edges_at(&t, region.x + i, region.y + j, e);
    z = raster_depth(&t, e);
    raster_barycentrics(&t, e, z, b);
  }
  pixel_triangle[at] = id;
  pixel_barycentrics[2 * at + 0] = b[0];
  pixel_barycentrics[2 * at + 1] = b[1];
  pixel_depth[at] = z;
}
