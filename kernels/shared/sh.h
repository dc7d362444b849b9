/* The real spherical-harmonic basis of DESIGN.md §5 up to band 2, written once for the shading kernel,
   its C++ twin and the solver's derivatives: k = l² + l + m, no Condon–Shortley phase, evaluated on a unit
   vector n = (x, y, z). Light rows hold irradiance/π (the cosine lobe folded in), 3 floats (R, G, B) per
   coefficient: light[3k + c]. */
#ifndef FACELAB_SHARED_SH_H
#define FACELAB_SHARED_SH_H

#include "shared/portable.h"

#define FL_SH_COUNT 9

/* The constants: sqrt(1/4π), sqrt(3/4π), sqrt(15/4π), sqrt(5/16π), sqrt(15/16π). */
#define FL_SH_C0 0.282095f
#define FL_SH_C1 0.488603f
#define FL_SH_C2 1.092548f
#define FL_SH_C3 0.315392f
#define FL_SH_C4 0.546274f

/* y[k] = Y_k(n). */
FL_FN void fl_sh_basis(const float* n, float* y) {
  const float x = n[0], yy = n[1], z = n[2];
  y[0] = FL_SH_C0;
  y[1] = FL_SH_C1 * yy;
  y[2] = FL_SH_C1 * z;
  y[3] = FL_SH_C1 * x;
  y[4] = FL_SH_C2 * (x * yy);
  y[5] = FL_SH_C2 * (yy * z);
  y[6] = FL_SH_C3 * (3.0f * (z * z) - 1.0f);
  y[7] = FL_SH_C2 * (x * z);
  y[8] = FL_SH_C4 * (x * x - yy * yy);
}

/* The 3 × 9 Jacobian of the basis polynomials: dy[9j + k] = ∂Y_k/∂n_j, with (x, y, z) treated as free
   variables. The solver chains it with the normalisation, ∂n/∂m = (I − n nᵀ)/|m| for the interpolated
   normal m, so the derivative never leaves the sphere. */
FL_FN void fl_sh_basis_gradient(const float* n, float* dy) {
  const float x = n[0], yy = n[1], z = n[2];
  for (int i = 0; i < 3 * FL_SH_COUNT; ++i) dy[i] = 0.0f;
  float* dx = dy;
  float* dyy = dy + FL_SH_COUNT;
  float* dz = dy + 2 * FL_SH_COUNT;
  dyy[1] = FL_SH_C1;
  dz[2] = FL_SH_C1;
  dx[3] = FL_SH_C1;
  dx[4] = FL_SH_C2 * yy;
  dyy[4] = FL_SH_C2 * x;
  dyy[5] = FL_SH_C2 * z;
  dz[5] = FL_SH_C2 * yy;
  dz[6] = FL_SH_C3 * (6.0f * z);
  dx[7] = FL_SH_C2 * z;
  dz[7] = FL_SH_C2 * x;
  dx[8] = FL_SH_C4 * (2.0f * x);
  dyy[8] = FL_SH_C4 * (-2.0f * yy);
}

/* rgb = Σ_k light_k · Y_k(n), summed in increasing k. */
FL_FN void fl_sh_irradiance(const float* light, const float* n, float* rgb) {
  float y[FL_SH_COUNT];
  fl_sh_basis(n, y);
  for (int c = 0; c < 3; ++c) {
    float sum = 0.0f;
    for (int k = 0; k < FL_SH_COUNT; ++k) sum = sum + light[3 * k + c] * y[k];
    rgb[c] = sum;
  }
}

#endif
