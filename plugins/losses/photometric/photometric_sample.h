/* The photometric term's per-sample function (DESIGN.md §5): the plate against the rig's shading at the surface
   point the visibility buffer found, one residual per colour channel,
     r_c = I_c(u, v) − a_c · (Σ_k L_kc Y_k(n) + V · K_c · max(0, n·d)) − s · F(n·v) · Σ_k L_kc Ŷ_k(r),
   the diffuse part with the key light (direction d, radiance K, the sample's frozen visibility V toward it) and
   the engine's white specular lobe: the SH light's radiance along the mirrored view r (Ŷ = radiance_sh) weighted
   by the actor's scale s and skin's Fresnel F (facelab_skin_fresnel). The plate's colour moves with the sample's
   projection (d_uv = ∇I); the shading moves with the normal, the albedo, the light, the key, the scale s and,
   through the view, the position. Compiled for the device by the engine and for the host by the plugin. */
#ifndef FACELAB_PHOTOMETRIC_SAMPLE_H
#define FACELAB_PHOTOMETRIC_SAMPLE_H

FACELAB_SAMPLE_FN int photometric_sample(const facelab_sample* s, FACELAB_SAMPLE_PARAMS const float* params,
                                         float* residuals, facelab_sample_derivatives* d) {
  (void)params;
  const float* v = s->view;
  const float* n = s->n;
  const float nv = (n[0] * v[0] + n[1] * v[1]) + n[2] * v[2];
  float dfresnel; /* ∂(sF)/∂(n·v) */
  const float skin = facelab_skin_fresnel(nv, &dfresnel);
  const float fresnel = s->specular * skin;
  dfresnel = s->specular * dfresnel;
  const float distance2 = (s->x[0] * s->x[0] + s->x[1] * s->x[1]) + s->x[2] * s->x[2];
  const float inverse_distance = 1.0f / FACELAB_SAMPLE_SQRT(distance2);
  const float* d_key = s->key_direction;
  const float key_cosine = (n[0] * d_key[0] + n[1] * d_key[1]) + n[2] * d_key[2];
  const float key_lit = key_cosine > 0.0f ? s->key_visibility : 0.0f; /* ∂ V·max(0, n·d) / ∂(n·d) */
  for (int ch = 0; ch < 3; ++ch) {
    float irradiance = 0.0f, radiance = 0.0f;
    for (int k = 0; k < 9; ++k) {
      irradiance = irradiance + s->light[3 * k + ch] * s->sh[k];
      radiance = radiance + s->light[3 * k + ch] * s->radiance_sh[k];
    }
    const float key = key_lit * key_cosine; /* V · max(0, n·d) */
    irradiance = irradiance + s->key_radiance[ch] * key;
    residuals[ch] = (s->plate[ch] - s->albedo[ch] * irradiance) - fresnel * radiance;
    const float key_slope = s->albedo[ch] * s->key_radiance[ch] * key_lit; /* −∂r/∂(n·d) */
    for (int j = 0; j < 3; ++j) {
      d->d_key_radiance[ch][j] = j == ch ? -s->albedo[ch] * key : 0.0f;
      d->d_key_direction[ch][j] = -key_slope * n[j];
    }
    d->d_specular[ch] = -skin * radiance;
    d->d_uv[ch][0] = s->plate_du[ch];
    d->d_uv[ch][1] = s->plate_dv[ch];
    /* ∂radiance/∂r, then the specular's derivatives along n and v (r = 2(n·v)n − v). */
    float gr[3];
    for (int j = 0; j < 3; ++j) {
      float sum = 0.0f;
      for (int k = 0; k < 9; ++k) sum = sum + s->light[3 * k + ch] * s->radiance_sh_dr[9 * j + k];
      gr[j] = fresnel * sum;
    }
    const float gn = (gr[0] * n[0] + gr[1] * n[1]) + gr[2] * n[2];
    float spec_v[3];
    for (int j = 0; j < 3; ++j) {
      float dn = 0.0f;
      for (int k = 0; k < 9; ++k) dn = dn + s->light[3 * k + ch] * s->sh_dn[9 * j + k];
      const float spec_n = dfresnel * radiance * v[j] + 2.0f * (nv * gr[j] + v[j] * gn);
      spec_v[j] = dfresnel * radiance * n[j] + (2.0f * n[j] * gn - gr[j]);
      d->d_n[ch][j] = (-s->albedo[ch] * dn - spec_n) - key_slope * d_key[j];
      d->d_albedo[ch][j] = j == ch ? -irradiance : 0.0f;
    }
    /* v = −x/|x|: ∂v/∂x = −(I − v vᵀ)/|x|, and the residual is minus the specular. */
    const float vs = (v[0] * spec_v[0] + v[1] * spec_v[1]) + v[2] * spec_v[2];
    for (int j = 0; j < 3; ++j) d->d_x[ch][j] = (spec_v[j] - v[j] * vs) * inverse_distance;
    for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) d->d_light[ch][i] = 0.0f;
    for (int k = 0; k < 9; ++k) d->d_light[ch][3 * k + ch] = -(s->albedo[ch] * s->sh[k] + fresnel * s->radiance_sh[k]);
  }
  return 3;
}

#endif
