/* The arithmetic of the photometric linearisation (DESIGN.md §5, §6), written once for kernels/linearize.cl
   and its twin (engine/src/solve/linearize.cpp): the plate's cubic B-spline interpolant and its exact gradient,
   a surface sample's quantities (facelab_sample of plugin/loss_sample.h), the chain from a loss term's
   per-sample derivatives to the parameters, and the robust losses of the IRLS weights.

   Parameters of one frame, in column order: pose (axis-angle r, then t), then "geometric" columns (expression
   weights and identity modes: each a combination of at most two rig shapes, which is how mouthClose = s·jawOpen
   enters), then the 27 light coefficients, the key light's 5 (radiance RGB, then the direction's steps along its
   two tangents) when the shot has one, and last the actor's specular scale when it is solved.
   X_cam = Exp(r)·R₀·X_rig + t, so with the left Jacobian J_l of SO(3)
   ∂X_cam/∂r = −[X_cam − t]× J_l and, for the normal, ∂n/∂r = −[n]× J_l. A geometric column moves the normal
   too: most of an expression's signal on smooth skin is shading, so the rows carry the exact ∂n/∂θ of the
   interpolated vertex normal, chained from each vertex's ∂n_v/∂θ (kernels/normal_derivatives.cl). */
#ifndef FACELAB_SHARED_LINEARIZE_H
#define FACELAB_SHARED_LINEARIZE_H

#include "facelab/plugin/loss_sample.h"
#include "shared/normals.h"
#include "shared/portable.h"
#include "shared/projection.h"
#include "shared/shading.h"

#ifdef __OPENCL_VERSION__
#define FL_FLOOR floor
#define FL_FABS fabs
#define FL_LOG log
#define FL_ISFINITE isfinite
#else
#include <math.h>
#define FL_FLOOR floorf
#define FL_FABS fabsf
#define FL_LOG logf
#define FL_ISFINITE isfinite
#endif

/* Column kinds of the frame's column table (4 ints per column: kind, index, shape a, shape b; 2 floats:
   coefficients of the two shapes). */
#define FL_COLUMN_ROTATION 0  /* index: axis 0..2 */
#define FL_COLUMN_TRANSLATION 1
#define FL_COLUMN_GEOMETRIC 2 /* Σ coefficient · shape delta (shape −1: none) */
#define FL_COLUMN_LIGHT 3     /* index: 3k + c */
#define FL_COLUMN_SPECULAR 4  /* the actor's specular scale (a per-actor column, as the identity's) */
#define FL_COLUMN_KEY 5       /* index 0..2: the key's radiance c; 3, 4: its direction along tangent index − 3 */

/* Robust losses: ρ(r) and the IRLS weight ρ'(r)/r, with ρ(r) = r²/2 near 0 for every kind. */
#define FL_ROBUST_NONE 0
#define FL_ROBUST_HUBER 1
#define FL_ROBUST_CAUCHY 2

/* The frame's constants: pose rows [R | t] (12), J_l (9, row-major), camera fx, fy, cx, cy, k1, k2 (6), the actor's
   specular scale (1), the key light (FL_KEY_FLOATS: direction, radiance) and its direction's two tangents (6). */
#define FL_FRAME_POSE 0
#define FL_FRAME_JL 12
#define FL_FRAME_CAMERA 21
#define FL_FRAME_SPECULAR 27
#define FL_FRAME_KEY 28
#define FL_FRAME_KEY_TANGENTS 34
#define FL_FRAME_FLOATS 40

FL_FN float fl_robust_cost(int kind, float scale, float r) {
  const float a = FL_FABS(r);
  if (kind == FL_ROBUST_HUBER && a > scale) return scale * (a - 0.5f * scale);
  if (kind == FL_ROBUST_CAUCHY) return 0.5f * (scale * scale) * FL_LOG(1.0f + (r * r) / (scale * scale));
  return 0.5f * (r * r);
}

FL_FN float fl_robust_weight(int kind, float scale, float r) {
  const float a = FL_FABS(r);
  if (kind == FL_ROBUST_HUBER && a > scale) return scale / a;
  if (kind == FL_ROBUST_CAUCHY) return 1.0f / (1.0f + (r * r) / (scale * scale));
  return 1.0f;
}

/* Uniform cubic B-spline weights of the 4 texels i−1..i+2 at fraction f ∈ [0, 1), and their derivatives. */
FL_FN void fl_bspline(float f, float* w, float* dw) {
  const float g = 1.0f - f;
  w[0] = (g * g * g) / 6.0f;
  w[1] = (((3.0f * f - 6.0f) * f) * f + 4.0f) / 6.0f;
  w[2] = ((((-3.0f * f + 3.0f) * f + 3.0f) * f) + 1.0f) / 6.0f;
  w[3] = (f * f * f) / 6.0f;
  dw[0] = -0.5f * (g * g);
  dw[1] = (1.5f * f - 2.0f) * f;
  dw[2] = (-1.5f * f + 1.0f) * f + 0.5f;
  dw[3] = 0.5f * (f * f);
}

/* The plate's C² interpolant at continuous pixel (u, v) (DESIGN.md §4: texel i's centre is i + ½, so the
   spline's knot index is ⌊u − ½⌋), with texels clamped to the stored window. plate: RGB floats of the window
   window[0..3] = x0, y0, width, height in plate pixels. rgb, du, dv: 3 floats each. */
FL_FN void fl_sample_plate(FL_GLOBAL const float* plate, const int* window, float u, float v, float* rgb, float* du,
                           float* dv) {
  const float tu = u - 0.5f - (float)window[0];
  const float tv = v - 0.5f - (float)window[1];
  const float iu = FL_FLOOR(tu), iv = FL_FLOOR(tv);
  float wu[4], dwu[4], wv[4], dwv[4];
  fl_bspline(tu - iu, wu, dwu);
  fl_bspline(tv - iv, wv, dwv);
  for (int c = 0; c < 3; ++c) {
    rgb[c] = 0.0f;
    du[c] = 0.0f;
    dv[c] = 0.0f;
  }
  const int width = window[2], height = window[3];
  for (int b = 0; b < 4; ++b) {
    int y = (int)iv - 1 + b;
    y = y < 0 ? 0 : (y >= height ? height - 1 : y);
    float row[3] = {0.0f, 0.0f, 0.0f}, row_du[3] = {0.0f, 0.0f, 0.0f};
    for (int a = 0; a < 4; ++a) {
      int x = (int)iu - 1 + a;
      x = x < 0 ? 0 : (x >= width ? width - 1 : x);
      FL_GLOBAL const float* p = plate + 3 * ((long)y * width + x);
      for (int c = 0; c < 3; ++c) {
        row[c] = row[c] + wu[a] * p[c];
        row_du[c] = row_du[c] + dwu[a] * p[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      rgb[c] = rgb[c] + wv[b] * row[c];
      du[c] = du[c] + wv[b] * row_du[c];
      dv[c] = dv[c] + dwv[b] * row[c];
    }
  }
}

/* ∂(u, v)/∂X_cam (2 × 3, row-major) of shared/projection.h's fl_project. */
FL_FN void fl_project_jacobian(const float* camera, const float* x, float* j) {
  const float iz = 1.0f / x[2];
  const float xn = x[0] * iz, yn = x[1] * iz;
  const float r2 = xn * xn + yn * yn;
  const float radial = 1.0f + camera[4] * r2 + camera[5] * (r2 * r2);
  const float dradial = camera[4] + 2.0f * camera[5] * r2; /* ∂radial/∂r² */
  const float du_dxn = camera[0] * (radial + 2.0f * xn * xn * dradial);
  const float du_dyn = camera[0] * (2.0f * xn * yn * dradial);
  const float dv_dxn = camera[1] * (2.0f * xn * yn * dradial);
  const float dv_dyn = camera[1] * (radial + 2.0f * yn * yn * dradial);
  /* ∂xn/∂X = (1/z, 0, −xn/z), ∂yn/∂X = (0, 1/z, −yn/z). */
  j[0] = du_dxn * iz;
  j[1] = du_dyn * iz;
  j[2] = -(du_dxn * xn + du_dyn * yn) * iz;
  j[3] = dv_dxn * iz;
  j[4] = dv_dyn * iz;
  j[5] = -(dv_dxn * xn + dv_dyn * yn) * iz;
}

/* Zeroes the derivatives appended to facelab_sample_derivatives after ABI 1.2, which a term built against an
   older ABI does not know to write (plugin/loss_sample.h). */
FL_FN void fl_clear_appended_derivatives(facelab_sample_derivatives* d) {
  for (int m = 0; m < FACELAB_SAMPLE_MAX_RESIDUALS; ++m) {
    d->d_specular[m] = 0.0f;
    for (int c = 0; c < 3; ++c) {
      d->d_key_radiance[m][c] = 0.0f;
      d->d_key_direction[m][c] = 0.0f;
    }
  }
}

#define FL_KEY_COLUMNS 5

/* Residual m's derivatives along the key light's columns (FL_COLUMN_KEY): the radiance's three, then the
   direction's along its two tangents, ∂r/∂d · t. */
FL_FN void fl_key_row(const facelab_sample_derivatives* d, int m, const float* frame, float* row) {
  for (int c = 0; c < 3; ++c) row[c] = d->d_key_radiance[m][c];
  for (int k = 0; k < 2; ++k) {
    const float* t = frame + FL_FRAME_KEY_TANGENTS + 3 * k;
    row[3 + k] = (d->d_key_direction[m][0] * t[0] + d->d_key_direction[m][1] * t[1]) + d->d_key_direction[m][2] * t[2];
  }
}

FL_FN void fl_cross(const float* a, const float* b, float* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The sample's quantities from the current evaluation: camera-space positions and normals and the albedo
   (3 floats per vertex), the triangle's vertex ids, the sample's (b1, b2) and its frozen visibility toward the key
   light. Returns 0 when the point is at or behind the camera. */
FL_FN int fl_sample_setup(FL_GLOBAL const float* camera_positions, FL_GLOBAL const float* normals,
                          FL_GLOBAL const float* albedo, const int* vertices, float b1, float b2,
                          float key_visibility, const float* frame, FL_GLOBAL const float* plate,
                          const int* window, const float* light, facelab_sample* s) {
  float w[3];
  fl_barycentric_weights(b1, b2, w);
  fl_interpolate3(camera_positions, vertices, w, s->x);
  fl_interpolate3(normals, vertices, w, s->n);
  fl_normalise3(s->n);
  fl_interpolate3(albedo, vertices, w, s->albedo);
  for (int k = 0; k < FACELAB_SAMPLE_LIGHT; ++k) s->light[k] = light[k];
  fl_sh_basis(s->n, s->sh);
  fl_sh_basis_gradient(s->n, s->sh_dn);
  if (!(s->x[2] > 1e-3f)) return 0;
  fl_view_reflection(s->x, s->n, s->view, s->reflection);
  fl_sh_radiance_basis(s->reflection, s->radiance_sh, s->radiance_sh_dr);
  s->specular = frame[FL_FRAME_SPECULAR];
  for (int c = 0; c < 3; ++c) {
    s->key_direction[c] = frame[FL_FRAME_KEY + c];
    s->key_radiance[c] = frame[FL_FRAME_KEY + 3 + c];
  }
  s->key_visibility = key_visibility;
  fl_project(frame + FL_FRAME_CAMERA, s->x, s->uv);
  fl_sample_plate(plate, window, s->uv[0], s->uv[1], s->plate, s->plate_du, s->plate_dv);
  return 1;
}

/* Residual m's derivative along the sample's camera-space position, g = d_uv·∂π/∂X + d_x, and along the
   pose rotation, J_lᵀ((X − t) × g + n × d_n): the parts of its Jacobian row shared by every column. */
FL_FN void fl_row_header(const facelab_sample* s, const facelab_sample_derivatives* d, int m, const float* frame,
                         float* g, float* rotation) {
  float jp[6];
  fl_project_jacobian(frame + FL_FRAME_CAMERA, s->x, jp);
  for (int c = 0; c < 3; ++c) g[c] = (d->d_uv[m][0] * jp[c] + d->d_uv[m][1] * jp[3 + c]) + d->d_x[m][c];
  const float p[3] = {s->x[0] - frame[FL_FRAME_POSE + 3], s->x[1] - frame[FL_FRAME_POSE + 7],
                      s->x[2] - frame[FL_FRAME_POSE + 11]};
  float pg[3], nd[3];
  fl_cross(p, g, pg);
  fl_cross(s->n, d->d_n[m], nd);
  const float q[3] = {pg[0] + nd[0], pg[1] + nd[1], pg[2] + nd[2]};
  const float* jl = frame + FL_FRAME_JL;
  for (int c = 0; c < 3; ++c) rotation[c] = (jl[c] * q[0] + jl[3 + c] * q[1]) + jl[6 + c] * q[2];
}

/* A geometric column's rig-space motion of vertex v: coef_a Δ_a[v] + coef_b Δ_b[v] (shape −1: none), deltas
   vertex-major with `shapes` shapes of 3 floats per vertex, so that the columns of one vertex are one run of
   memory (a CPU's cache lines, a GPU's coalesced reads across the columns). */
FL_FN void fl_shape_delta(FL_GLOBAL const float* deltas, int shapes, int vertex, int shape_a, float coef_a,
                          int shape_b, float coef_b, float* out) {
  FL_GLOBAL const float* of_vertex = deltas + 3 * (long)vertex * shapes;
  for (int c = 0; c < 3; ++c) {
    float value = 0.0f;
    if (shape_a >= 0) value = value + coef_a * of_vertex[3 * shape_a + c];
    if (shape_b >= 0) value = value + coef_b * of_vertex[3 * shape_b + c];
    out[c] = value;
  }
}

/* R·d with R the frame's pose rotation: a rig-space motion in camera space. */
FL_FN void fl_rotate(const float* frame, const float* d, float* out) {
  const float* pose = frame + FL_FRAME_POSE;
  for (int r = 0; r < 3; ++r) out[r] = (pose[4 * r] * d[0] + pose[4 * r + 1] * d[1]) + pose[4 * r + 2] * d[2];
}

/* ∂X_cam/∂θ of a geometric column: R · Σ_i w_i (coef_a Δ_a[v_i] + coef_b Δ_b[v_i]). */
/* The sample's normal is n = m / |m| with m = Σ_i w_i n_i (fl_sample_setup), so d_n · ∂n/∂θ = h · Σ_i w_i ∂n_i/∂θ
   with h = (I − n nᵀ) d_n / |m|: the part of a residual's row that every geometric column shares. */
FL_FN void fl_normal_chain(FL_GLOBAL const float* normals, const int* vertices, const float* w, const float* n,
                           const float* d_n, float* h) {
  float m[3];
  fl_interpolate3(normals, vertices, w, m);
  normals_normalise_derivative(n, FL_SQRT((m[0] * m[0] + m[1] * m[1]) + m[2] * m[2]), d_n, h);
}

/* kernels/normal_derivatives.cl's table: per vertex and block of FL_COLUMN_BLOCK consecutive columns, 6 runs of
   the block's columns: the x, y, z of the vertex's camera-space motion R·(coef_a Δ_a + coef_b Δ_b) along each
   column, then the x, y, z of its normal's derivative; 0 in the columns that are not geometric and in the
   padding up to fl_column_stride(columns). A run is one vector load (a CPU's float8, a GPU's coalesced read
   across work-items), and what one vertex's block holds lies in 3 cache lines. */
#define FL_COLUMN_BLOCK 8
FL_FN int fl_column_stride(int columns) { return (columns + FL_COLUMN_BLOCK - 1) / FL_COLUMN_BLOCK * FL_COLUMN_BLOCK; }
FL_FN long fl_column_entry(int vertex, int component, int column, int stride) {
  const long block = (long)vertex * (stride / FL_COLUMN_BLOCK) + column / FL_COLUMN_BLOCK;
  return (block * 6 + component) * FL_COLUMN_BLOCK + column % FL_COLUMN_BLOCK;
}

/* Σ_i w_i ∂X_i/∂θ and Σ_i w_i ∂n_i/∂θ of `column` at the sample, from that table. */
FL_FN void fl_column_directions(FL_GLOBAL const float* table, int columns, int column, const int* vertices,
                                const float* w, float* direction, float* turn) {
  const int stride = fl_column_stride(columns);
  for (int c = 0; c < 6; ++c) {
    const float value = (w[0] * table[fl_column_entry(vertices[0], c, column, stride)] +
                         w[1] * table[fl_column_entry(vertices[1], c, column, stride)]) +
                        w[2] * table[fl_column_entry(vertices[2], c, column, stride)];
    if (c < 3) direction[c] = value;
    else turn[c - 3] = value;
  }
}

#endif
