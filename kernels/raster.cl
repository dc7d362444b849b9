/* Visibility-buffer rasterisation (DESIGN.md §5). raster_project_vertices snaps every vertex once; then one of two
   methods, both ordering by the key (bits(z) << 32 | triangle id) and both giving the twin's buffer:

   Tile binning (the default): raster_bin_count sets each listed triangle up, keeps the setup and counts it
   into every tile its pixel range touches; raster_bin_offsets turns the counts into list offsets;
   raster_bin_fill writes each triangle into its tiles' lists; raster_tile, one work-item per tile, min-combines
   its triangles' keys into a private tile of keys and writes the winners' ids, barycentrics and depths. A
   list's order depends on scheduling, the minimum of a total order does not, so the result is deterministic.

   Atomic depth test: raster_cover, one work-item per triangle, min-combines keys into a region-sized `keys`
   buffer (cleared to RASTER_EMPTY_KEY by the host) with 64-bit atom_min, or without
   cl_khr_int64_extended_atomics (-DRASTER_CAS_MIN) an atom_cmpxchg loop (DESIGN.md §9); raster_resolve, one
   work-item per pixel, recomputes the winner's depth and barycentrics from its setup.

   Why binning by default (bench/render measures all three in the same rounds; bench/reports/render.json):
   it needs only int32 atomics, and per pixel it does less: one pass over a tile whose keys and triangles'
   setups stay in cache, where the atomic method pays a region-sized clear, an atomic per covered pixel
   scattered over the region and a resolve pass that reloads a setup per pixel. On PoCL (2 cores) it is
   clearly faster at 4K, ahead or level at 1080p, and at 640×480 its fixed binning cost (~2.5 ms: count,
   prefix sum, fill) makes atom_min as fast or faster. Both skip triangles whose setup fails (raster.h).

   Positions and indices are read with the buffer capacities, so an id or vertex index out of range is
   skipped rather than read out of bounds. */
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#ifndef RASTER_CAS_MIN
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable
#endif

#include "shared/raster.h"

#ifndef RASTER_TILE
#define RASTER_TILE 16 /* tile side in pixels */
#endif

__kernel void raster_project_vertices(__global const float* positions, int vertex_count, float4 camera,
                             __global RasterVertex* vertices) {
  const int v = get_global_id(0);
  if (v >= vertex_count) return;
  const float x_cam[3] = {positions[3 * v + 0], positions[3 * v + 1], positions[3 * v + 2]};
  float intrinsics[4];
  vstore4(camera, 0, intrinsics);
  RasterVertex out;
  raster_project(x_cam, intrinsics, &out);
  vertices[v] = out;
}

inline int raster_load(__global const RasterVertex* vertices, int vertex_capacity, __global const int* triangles,
                       int triangle_capacity, int id, int4 region, RasterTriangle* t) {
  if (id < 0 || id >= triangle_capacity) return 0;
  RasterVertex v[3];
  for (int k = 0; k < 3; ++k) {
    const int at = triangles[3 * id + k];
    if (at < 0 || at >= vertex_capacity) return 0;
    v[k] = vertices[at];
  }
  int bounds[4];
  vstore4(region, 0, bounds);
  return raster_setup(&v[0], &v[1], &v[2], bounds, t);
}

/* ---- Tile binning ---- */

/* tiles: tiles across, tiles down. Triangle k's tile range goes to tile_ranges[k] (x0, y0, x1, y1 inclusive;
   x0 > x1 when it draws nothing). */
__kernel void raster_bin_count(__global const RasterVertex* vertices, int vertex_capacity,
                               __global const int* triangles, int triangle_capacity,
                               __global const int* triangle_ids, int count, int4 region, int2 tiles,
                               __global RasterTriangle* setups, __global int4* tile_ranges,
                               volatile __global int* tile_counts) {
  const int k = get_global_id(0);
  if (k >= count) return;
  const int id = triangle_ids[k];
  RasterTriangle t;
  int4 range = (int4)(1, 0, 0, 0);
  if (raster_load(vertices, vertex_capacity, triangles, triangle_capacity, id, region, &t)) {
    setups[id] = t;
    range = (int4)((t.x_first - region.x) / RASTER_TILE, (t.y_first - region.y) / RASTER_TILE,
                   (t.x_last - region.x) / RASTER_TILE, (t.y_last - region.y) / RASTER_TILE);
    for (int ty = range.y; ty <= range.w; ++ty)
      for (int tx = range.x; tx <= range.z; ++tx) atomic_inc(tile_counts + ty * tiles.x + tx);
  }
  tile_ranges[k] = range;
}

/* One work-item: an exclusive prefix sum over the few hundred tiles; offsets[tile_count] is the total. */
__kernel void raster_bin_offsets(__global const int* tile_counts, int tile_count, __global int* offsets,
                                 __global int* cursors) {
  if (get_global_id(0) != 0) return;
  int sum = 0;
  for (int i = 0; i < tile_count; ++i) {
    offsets[i] = sum;
    cursors[i] = sum;
    sum += tile_counts[i];
  }
  offsets[tile_count] = sum;
}

/* Entries beyond `capacity` are dropped; the host, which learns the total only afterwards, then grows the
   lists and runs this pass and raster_tile again. */
__kernel void raster_bin_fill(__global const int* triangle_ids, int count, int2 tiles,
                              __global const int4* tile_ranges, volatile __global int* cursors,
                              __global int* tile_triangles, int capacity) {
  const int k = get_global_id(0);
  if (k >= count) return;
  const int4 range = tile_ranges[k];
  const int id = triangle_ids[k];
  for (int ty = range.y; ty <= range.w; ++ty)
    for (int tx = range.x; tx <= range.z; ++tx) {
      const int at = atomic_inc(cursors + ty * tiles.x + tx);
      if (at < capacity) tile_triangles[at] = id;
    }
}

/* One work-item per tile, row by row (the global size may be padded beyond the tile count). A triangle that
   takes a pixel leaves its depth and barycentrics there at once: the edge functions at the centre are the
   integers raster_edges_at gives, so they equal a resolve's after the fact, without a second setup load. */
__kernel void raster_tile(__global const RasterTriangle* setups, __global const int* offsets,
                          __global const int* tile_triangles, int capacity, int4 region, int2 tiles,
                          __global int* pixel_triangle, __global float* pixel_barycentrics,
                          __global float* pixel_depth) {
  const int tile = get_global_id(0);
  if (tile >= tiles.x * tiles.y) return;
  const int x0 = region.x + (tile % tiles.x) * RASTER_TILE, y0 = region.y + (tile / tiles.x) * RASTER_TILE;
  const int x1 = min(x0 + RASTER_TILE, region.z), y1 = min(y0 + RASTER_TILE, region.w);
  ulong keys[RASTER_TILE * RASTER_TILE];
  float depths[RASTER_TILE * RASTER_TILE], barycentrics[2 * RASTER_TILE * RASTER_TILE];
  for (int p = 0; p < RASTER_TILE * RASTER_TILE; ++p) keys[p] = RASTER_EMPTY_KEY;

  const int end = min(offsets[tile + 1], capacity);
  for (int at = offsets[tile]; at < end; ++at) {
    const int id = tile_triangles[at];
    const RasterTriangle t = setups[id];
    const int i0 = max(t.x_first, x0), i1 = min(t.x_last, x1 - 1);
    const int j0 = max(t.y_first, y0), j1 = min(t.y_last, y1 - 1);
    raster_i64 row[3];
    raster_edges_at(&t, i0, j0, row);
    for (int j = j0; j <= j1; ++j) {
      raster_i64 e[3] = {row[0], row[1], row[2]};
      const int line = (j - y0) * RASTER_TILE - x0;
      for (int i = i0; i <= i1; ++i) {
        if (raster_inside(&t, e)) {
          const float z = raster_depth(&t, e);
          const ulong key = raster_depth_key(z, id);
          if (key < keys[line + i]) {
            keys[line + i] = key;
            depths[line + i] = z;
            raster_barycentrics(&t, e, z, barycentrics + 2 * (line + i));
          }
        }
        for (int c = 0; c < 3; ++c) e[c] += t.step_x[c];
      }
      for (int c = 0; c < 3; ++c) row[c] += t.step_y[c];
    }
  }

  const int width = region.z - region.x;
  for (int j = y0; j < y1; ++j)
    for (int i = x0; i < x1; ++i) {
      const int p = (j - y0) * RASTER_TILE + (i - x0);
      const size_t out = (size_t)(j - region.y) * width + (i - region.x);
      const int covered = keys[p] != RASTER_EMPTY_KEY;
      pixel_triangle[out] = covered ? (int)(uint)keys[p] : -1;
      pixel_barycentrics[2 * out + 0] = covered ? barycentrics[2 * p + 0] : 0.0f;
      pixel_barycentrics[2 * out + 1] = covered ? barycentrics[2 * p + 1] : 0.0f;
      pixel_depth[out] = covered ? depths[p] : 0.0f;
    }
}

/* ---- Atomic depth test ---- */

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

__kernel void raster_cover(__global const RasterVertex* vertices, int vertex_capacity,
                           __global const int* triangles, int triangle_capacity,
                           __global const int* triangle_ids, int count, int4 region,
                           volatile __global ulong* keys, __global RasterTriangle* setups) {
  const int k = get_global_id(0);
  if (k >= count) return;
  const int id = triangle_ids[k];
  RasterTriangle t;
  if (!raster_load(vertices, vertex_capacity, triangles, triangle_capacity, id, region, &t)) return;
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
