/* The photometric term's per-sample function (DESIGN.md §5): r_c = I_c(u, v) − a_c · Σ_k L_kc Y_k(n), the plate
   against the rig's shading at the surface point the visibility buffer found, one residual per colour channel.
   The plate's colour moves with the sample's projection (d_uv = ∇I); the shading moves with the normal, the
   albedo and the light. Compiled for the device by the engine and for the host by the plugin. */
#ifndef FACELAB_PHOTOMETRIC_SAMPLE_H
#define FACELAB_PHOTOMETRIC_SAMPLE_H

FACELAB_SAMPLE_FN int photometric_sample(const facelab_sample* s, FACELAB_SAMPLE_PARAMS const float* params,
                                         float* residuals, facelab_sample_derivatives* d) {
  for (int c = 0; c < 3; ++c) {
    float irradiance = 0.0f;
    for (int k = 0; k < 9; ++k) irradiance = irradiance + s->light[3 * k + c] * s->sh[k];
    residuals[c] = s->plate[c] - s->albedo[c] * irradiance;
    d->d_uv[c][0] = s->plate_du[c];
    d->d_uv[c][1] = s->plate_dv[c];
    for (int j = 0; j < 3; ++j) {
      float dn = 0.0f;
      for (int k = 0; k < 9; ++k) dn = dn + s->light[3 * k + c] * s->sh_dn[9 * j + k];
      d->d_n[c][j] = -s->albedo[c] * dn;
      d->d_x[c][j] = 0.0f;
      d->d_albedo[c][j] = j == c ? -irradiance : 0.0f;
    }
    for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) d->d_light[c][i] = 0.0f;
    for (int k = 0; k < 9; ++k) d->d_light[c][3 * k + c] = -s->albedo[c] * s->sh[k];
  }
  return 3;
}

#endif
