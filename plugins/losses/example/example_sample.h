/* example: a complete device loss term, the one docs/plugins.md walks through. It compares luminance instead of
   colour, r = Y(I(u, v)) − Y(a ⊙ Σ_k L_k Y_k(n)) with Rec.709 weights: one residual per sample, for plates whose
   colour balance the SH light cannot follow. Written in the common subset of C99 and OpenCL C 1.2
   (facelab/plugin/loss_sample.h): example.c compiles it for the host and hands its text to the engine. */
#ifndef EXAMPLE_SAMPLE_H
#define EXAMPLE_SAMPLE_H

FACELAB_SAMPLE_FN int example_sample(const facelab_sample* s, FACELAB_SAMPLE_PARAMS const float* params,
                                     float* residuals, facelab_sample_derivatives* d) {
  const float luma[3] = {0.2126f, 0.7152f, 0.0722f};
  float r = 0.0f;
  for (int j = 0; j < 3; ++j) {
    d->d_n[0][j] = 0.0f;
    d->d_x[0][j] = 0.0f;
  }
  d->d_uv[0][0] = 0.0f;
  d->d_uv[0][1] = 0.0f;
  for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) d->d_light[0][i] = 0.0f;
  for (int c = 0; c < 3; ++c) {
    float irradiance = 0.0f;
    for (int k = 0; k < 9; ++k) irradiance = irradiance + s->light[3 * k + c] * s->sh[k];
    r = r + luma[c] * (s->plate[c] - s->albedo[c] * irradiance);
    d->d_uv[0][0] = d->d_uv[0][0] + luma[c] * s->plate_du[c];
    d->d_uv[0][1] = d->d_uv[0][1] + luma[c] * s->plate_dv[c];
    d->d_albedo[0][c] = -luma[c] * irradiance;
    for (int j = 0; j < 3; ++j) {
      float dn = 0.0f;
      for (int k = 0; k < 9; ++k) dn = dn + s->light[3 * k + c] * s->sh_dn[9 * j + k];
      d->d_n[0][j] = d->d_n[0][j] - luma[c] * s->albedo[c] * dn;
    }
    for (int k = 0; k < 9; ++k) d->d_light[0][3 * k + c] = -luma[c] * s->albedo[c] * s->sh[k];
  }
  residuals[0] = r;
  return 1;
}

#endif
