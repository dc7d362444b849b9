/* The arithmetic of visibility-buffer rasterisation (DESIGN.md §5), written once for kernels/raster.cl and
   rasterise_twin (engine/src/render/visibility_buffer.cpp), so both cover the same pixels (integer edge
   functions) and compute bit-identical depths and barycentrics (the same float operations in the same order).

   Policies, chosen for a face-capture renderer whose camera is never inside the head:
   - Near plane: a triangle with any vertex at camera z <= RASTER_NEAR_Z (or a non-finite one) is dropped
     whole, not clipped. The near plane only matters for broken poses, and a hole is a safer answer there
     than a partial surface whose barycentrics would need a second parameterisation.
   - Guard band: a triangle with a vertex projecting beyond ±RASTER_GUARD_PX pixels is dropped too; within
     it, snapped coordinates stay below 2^29 and every edge function fits in 64 bits. A vertex that far out
     is within a few percent of the near plane for any real camera.
   - Both sides are drawn: the depth test alone decides visibility, which is what profiles need (the ear and
     jaw overlap front-facing cheek triangles; culling by winding gets them wrong on folds).
   - Coverage: the pixel centre (i + ½, j + ½) inside the triangle, edge functions on vertices snapped to
     1/256 px, top-left rule once each triangle is oriented so that its edge functions are positive inside
     (so a shared edge belongs to exactly one of its two triangles, whatever their windings).
   - Depth: 1/z is affine in screen space, interpolated from vertex 0 as 1/z₀ + l₁(1/z₁ − 1/z₀) +
     l₂(1/z₂ − 1/z₀), so a triangle of constant depth gets exactly that depth, and equal-depth overlaps tie
     exactly (and resolve to the lower id through the key). */
#ifndef FACELAB_SHARED_RASTER_H
#define FACELAB_SHARED_RASTER_H

#include "shared/portable.h"
#include "shared/projection.h"

#ifdef __OPENCL_VERSION__
typedef long raster_i64;
typedef ulong raster_u64;
#define RASTER_RINT rint
FL_FN uint raster_float_bits(float f) { return as_uint(f); }
#else
#include <cmath>
#include <cstdint>
#include <cstring>
typedef std::int64_t raster_i64;
typedef std::uint64_t raster_u64;
#define RASTER_RINT std::rint
FL_FN unsigned raster_float_bits(float f) {
  unsigned bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}
#endif

#define RASTER_SUBPIXEL 256            /* snapping grid: 1/256 px */
#define RASTER_HALF_PIXEL 128          /* a pixel centre's offset on that grid */
#define RASTER_NEAR_Z 1e-3f            /* camera-space z (rig units) at or before which a vertex is dropped */
#define RASTER_GUARD_PX 2097152.0f     /* 2^21 px */
#define RASTER_EMPTY_KEY 0xFFFFFFFFFFFFFFFFUL

/* One vertex projected for rasterisation: snapped position (1/256 px; within the guard band it fits an int)
   and 1/z, computed once per vertex and shared by its triangles. */
typedef struct {
  int x, y;
  float inv_z;
  int usable;  /* 0: at or before the near plane, beyond the guard band or not finite */
} RasterVertex;

/* One triangle set up for a region: snapped vertices, oriented edge functions, pixel range, 1/z plane. */
typedef struct {
  raster_i64 x[3], y[3];       /* snapped vertices, 1/256 px */
  raster_i64 step_x[3];        /* change of each oriented edge function per pixel step in x and in y */
  raster_i64 step_y[3];
  raster_i64 bias[3];          /* 0 for a top or left edge (a centre on it is inside), −1 otherwise */
  raster_i64 area;             /* twice the screen area in grid units², > 0 after orientation */
  int orientation;             /* 1 as given, −1 when the projected triangle winds the other way */
  int x_first, x_last, y_first, y_last;  /* pixels whose centres lie in the bounding box, inside the region */
  float inv_area;              /* 1 / area */
  float inv_z0, d_inv_z1, d_inv_z2;  /* 1/z₀ and 1/zₖ − 1/z₀ */
  float inv_z1, inv_z2;
} RasterTriangle;

/* ⌊a / 256⌋ for |a| < 2^40 by a shift of a non-negative value (a right shift of a negative one is
   implementation-defined in C++17, and a 64-bit division costs tens of cycles per call). */
#define RASTER_FLOOR_OFFSET ((raster_i64)1 << 40)
FL_FN raster_i64 raster_floor_pixel(raster_i64 a) {
  return (raster_i64)((raster_u64)(a + RASTER_FLOOR_OFFSET) >> 8) - (RASTER_FLOOR_OFFSET >> 8);
}

FL_FN raster_i64 raster_edge(raster_i64 ax, raster_i64 ay, raster_i64 bx, raster_i64 by, raster_i64 px,
                             raster_i64 py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}

/* The edge from a to b, oriented so that the triangle's inside is positive: top (horizontal, inside below in
   the y-down image) or left (going up) edges include their centres. */
FL_FN raster_i64 raster_top_left_bias(raster_i64 dx, raster_i64 dy) {
  return (dy < 0 || (dy == 0 && dx > 0)) ? 0 : -1;
}

/* camera: fx, fy, cx, cy. */
FL_FN void raster_project(const float* x_cam, const float* camera, RasterVertex* v) {
  const float pinhole[6] = {camera[0], camera[1], camera[2], camera[3], 0.0f, 0.0f};
  float pixel[2];
  fl_project(pinhole, x_cam, pixel);
  v->usable = x_cam[2] > RASTER_NEAR_Z && pixel[0] > -RASTER_GUARD_PX && pixel[0] < RASTER_GUARD_PX &&
              pixel[1] > -RASTER_GUARD_PX && pixel[1] < RASTER_GUARD_PX;
  v->x = v->usable ? (int)RASTER_RINT(pixel[0] * (float)RASTER_SUBPIXEL) : 0;
  v->y = v->usable ? (int)RASTER_RINT(pixel[1] * (float)RASTER_SUBPIXEL) : 0;
  v->inv_z = 1.0f / x_cam[2];
}

/* region: x0, y0, x1, y1 (pixels [x0, x1) × [y0, y1)). Returns 0 when the triangle is dropped (a vertex not
   usable, zero area) or covers no pixel centre of the region's bounding box. */
FL_FN int raster_setup(const RasterVertex* v0, const RasterVertex* v1, const RasterVertex* v2,
                       const int* region, RasterTriangle* t) {
  if (!v0->usable || !v1->usable || !v2->usable) return 0;
  t->x[0] = v0->x;
  t->y[0] = v0->y;
  t->x[1] = v1->x;
  t->y[1] = v1->y;
  t->x[2] = v2->x;
  t->y[2] = v2->y;
  raster_i64 min_x = t->x[0], max_x = t->x[0], min_y = t->y[0], max_y = t->y[0];
  for (int k = 1; k < 3; ++k) {
    min_x = t->x[k] < min_x ? t->x[k] : min_x;
    max_x = t->x[k] > max_x ? t->x[k] : max_x;
    min_y = t->y[k] < min_y ? t->y[k] : min_y;
    max_y = t->y[k] > max_y ? t->y[k] : max_y;
  }
  /* Centre of pixel i: i·256 + 128 on the grid. */
  const raster_i64 x_first = -raster_floor_pixel(RASTER_HALF_PIXEL - min_x);
  const raster_i64 x_last = raster_floor_pixel(max_x - RASTER_HALF_PIXEL);
  const raster_i64 y_first = -raster_floor_pixel(RASTER_HALF_PIXEL - min_y);
  const raster_i64 y_last = raster_floor_pixel(max_y - RASTER_HALF_PIXEL);
  t->x_first = (int)(x_first > region[0] ? x_first : region[0]);
  t->x_last = (int)(x_last < region[2] - 1 ? x_last : region[2] - 1);
  t->y_first = (int)(y_first > region[1] ? y_first : region[1]);
  t->y_last = (int)(y_last < region[3] - 1 ? y_last : region[3] - 1);
  if (t->x_first > t->x_last || t->y_first > t->y_last) return 0;

  const raster_i64 area = raster_edge(t->x[0], t->y[0], t->x[1], t->y[1], t->x[2], t->y[2]);
  if (area == 0) return 0;
  t->orientation = area > 0 ? 1 : -1;
  t->area = area > 0 ? area : -area;

  /* Edge k is opposite vertex k: from vertex k+1 to vertex k+2. */
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    const raster_i64 dx = (t->x[b] - t->x[a]) * t->orientation;
    const raster_i64 dy = (t->y[b] - t->y[a]) * t->orientation;
    t->step_x[k] = -dy * RASTER_SUBPIXEL;
    t->step_y[k] = dx * RASTER_SUBPIXEL;
    t->bias[k] = raster_top_left_bias(dx, dy);
  }

  t->inv_area = 1.0f / (float)t->area;
  t->inv_z0 = v0->inv_z;
  t->inv_z1 = v1->inv_z;
  t->inv_z2 = v2->inv_z;
  t->d_inv_z1 = t->inv_z1 - t->inv_z0;
  t->d_inv_z2 = t->inv_z2 - t->inv_z0;
  return 1;
}

/* The oriented edge functions at the centre of pixel (i, j): e[k] is twice the area of the sub-triangle
   opposite vertex k, so e[k] / area is vertex k's screen-space barycentric. */
FL_FN void raster_edges_at(const RasterTriangle* t, int i, int j, raster_i64* e) {
  const raster_i64 px = (raster_i64)i * RASTER_SUBPIXEL + RASTER_HALF_PIXEL;
  const raster_i64 py = (raster_i64)j * RASTER_SUBPIXEL + RASTER_HALF_PIXEL;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    e[k] = raster_edge(t->x[a], t->y[a], t->x[b], t->y[b], px, py) * t->orientation;
  }
}

FL_FN int raster_inside(const RasterTriangle* t, const raster_i64* e) {
  return e[0] + t->bias[0] >= 0 && e[1] + t->bias[1] >= 0 && e[2] + t->bias[2] >= 0;
}

FL_FN float raster_depth(const RasterTriangle* t, const raster_i64* e) {
  const float l1 = (float)e[1] * t->inv_area;
  const float l2 = (float)e[2] * t->inv_area;
  return 1.0f / (t->inv_z0 + l1 * t->d_inv_z1 + l2 * t->d_inv_z2);
}

/* Perspective-correct barycentrics of vertices 1 and 2 at a pixel whose depth is z = raster_depth(t, e). */
FL_FN void raster_barycentrics(const RasterTriangle* t, const raster_i64* e, float z, float* b) {
  const float l1 = (float)e[1] * t->inv_area;
  const float l2 = (float)e[2] * t->inv_area;
  b[0] = l1 * t->inv_z1 * z;
  b[1] = l2 * t->inv_z2 * z;
}

/* Depth order (z, triangle id): z > 0, and a positive float's bits order like its value as an unsigned. */
FL_FN raster_u64 raster_depth_key(float z, int triangle) {
  return ((raster_u64)raster_float_bits(z) << 32) | (raster_u64)(unsigned)triangle;
}

#endif
