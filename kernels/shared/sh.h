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

/* The light's rows hold irradiance/π: the radiance's SH coefficients times Â_l/π (shading.h's
   irradiance_from_radiance). (π/Â_l) Y_k(d) is therefore the basis in which Σ_k light_k (π/Â_l) Y_k(d) is the
   radiance the light sends from direction d, band-limited to l ≤ 2: what a specular lobe reflects (one as wide as
   the light's bands needs no further blur). */
#define FL_SH_RADIANCE_BAND1 1.5f /* π / (2π/3) */
#define FL_SH_RADIANCE_BAND2 4.0f /* π / (π/4) */
FL_FN float fl_sh_radiance_band(int k) { return k == 0 ? 1.0f : (k < 4 ? FL_SH_RADIANCE_BAND1 : FL_SH_RADIANCE_BAND2); }

/* y[k] = (π/Â_l) Y_k(d) and dy[9j + k] = its ∂/∂d_j (as fl_sh_basis_gradient). */
FL_FN void fl_sh_radiance_basis(const float* d, float* y, float* dy) {
  fl_sh_basis(d, y);
  fl_sh_basis_gradient(d, dy);
  for (int k = 1; k < FL_SH_COUNT; ++k) {
    const float band = fl_sh_radiance_band(k);
    y[k] = band * y[k];
    for (int j = 0; j < 3; ++j) dy[FL_SH_COUNT * j + k] = band * dy[FL_SH_COUNT * j + k];
  }
}

/* rgb = Σ_k light_k (π/Â_l) Y_k(d): the radiance from direction d. */
FL_FN void fl_sh_radiance(const float* light, const float* d, float* rgb) {
  float y[FL_SH_COUNT];
  fl_sh_basis(d, y);
  for (int c = 0; c < 3; ++c) {
    float sum = 0.0f;
    for (int k = 0; k < FL_SH_COUNT; ++k) sum = sum + light[3 * k + c] * (fl_sh_radiance_band(k) * y[k]);
    rgb[c] = sum;
  }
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
