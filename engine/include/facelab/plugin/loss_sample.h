/* The per-sample function of a device loss term (DESIGN.md §7, kind FACELAB_LOSS_DEVICE), written once in the
 * common subset of C99 and OpenCL C 1.2: the engine compiles it into its linearisation kernel (the plugin's
 * source text) and calls the same function compiled into the plugin for its C++ twin and the gradient check.
 *
 *   int <plugin>_sample(const facelab_sample* s, FACELAB_SAMPLE_PARAMS const float* params,
 *                       float* residuals, facelab_sample_derivatives* d);
 *
 * returns how many residuals (at most FACELAB_SAMPLE_MAX_RESIDUALS) it wrote, and for each residual m its
 * derivatives with respect to the per-sample quantities; the engine chains them to the parameters:
 *   ∂r/∂θ = (d_uv · ∂π/∂X + d_x) · ∂X/∂θ + d_n · ∂n/∂θ + d_albedo · ∂a/∂θ + d_light · ∂L/∂θ
 *           + d_specular · ∂s/∂θ + d_key_radiance · ∂K/∂θ + d_key_direction · ∂d/∂θ.
 * Fill every derivative of every residual written (the engine does not clear them, except those added after
 * ABI 1.2: d_specular, d_key_radiance, d_key_direction). No float3
 * here: the layout is the same on every device and in C. Symbols carry the plugin's name as prefix. */
#ifndef FACELAB_PLUGIN_LOSS_SAMPLE_H
#define FACELAB_PLUGIN_LOSS_SAMPLE_H

#ifdef __OPENCL_VERSION__
#define FACELAB_SAMPLE_FN inline
#define FACELAB_SAMPLE_PARAMS __constant
#define FACELAB_SAMPLE_SQRT sqrt
#else
#include <math.h>
#define FACELAB_SAMPLE_FN static inline
#define FACELAB_SAMPLE_PARAMS
#define FACELAB_SAMPLE_SQRT sqrtf /* float on both sides (link libm) */
#endif

#define FACELAB_SAMPLE_MAX_RESIDUALS 3
#define FACELAB_SAMPLE_LIGHT 27 /* 9 SH coefficients × RGB, light[3k + c] (DESIGN.md §5) */
#define FACELAB_SAMPLE_MAX_PARAMS 16

/* One surface sample at the current parameters. Linear RGB throughout. */
typedef struct facelab_sample {
  float x[3];            /* camera-space position (rig units) */
  float n[3];            /* unit normal, camera space */
  float albedo[3];       /* interpolated per-vertex albedo */
  float uv[2];           /* continuous pixel position of x on the plate (DESIGN.md §4) */
  float plate[3];        /* the plate's colour at uv (the cubic B-spline interpolant) */
  float plate_du[3];     /* its exact derivative along u */
  float plate_dv[3];     /* and along v */
  float light[FACELAB_SAMPLE_LIGHT];
  /* The engine's SH basis at n (DESIGN.md §5, k = l² + l + m) and its gradient, sh_dn[9j + k] = ∂Y_k/∂n_j,
   * so that a term shades exactly as the renderer does without a copy of the basis. */
  float sh[9];
  float sh_dn[27];
  /* ABI 1.3. The view: v = −x/|x|, the unit vector from the sample to the camera, and r = 2(n·v)n − v, the
   * direction the camera sees mirrored in the surface. radiance_sh[k] = (π/Â_l) Y_k(r): Σ_k light[3k + c] ·
   * radiance_sh[k] is the radiance the SH light sends along −r (the light rows hold irradiance/π), what a
   * specular lobe reflects; radiance_sh_dr[9j + k] = ∂radiance_sh[k]/∂r_j. A term chains ∂r/∂n and ∂r/∂x itself
   * (∂v/∂x = −(I − v vᵀ)/|x|). `specular` is the actor's scale of the engine's specular lobe (the shot's
   * actors[].specular: 1 skin's, 0 none), weighted by facelab_skin_fresnel below. Appended, so that a term built
   * against ABI 1.2 reads the fields it knows. */
  float view[3];
  float reflection[3];
  float radiance_sh[9];
  float radiance_sh_dr[27];
  float specular;
  /* ABI 1.4. The key light (docs/design.md §5): a directional light beside the SH light, key_direction the unit
   * vector toward it, key_radiance its RGB in the light rows' units (an unshadowed surface of albedo a facing it
   * gains a·key_radiance), key_visibility 1 where the sample sees it and 0 in its cast shadow (the engine's Embree
   * test, frozen within a linearisation, so it has no derivative). The engine's image model adds
   * a_c · key_visibility · key_radiance_c · max(0, n·key_direction) to the diffuse; radiance 0: no key. */
  float key_direction[3];
  float key_radiance[3];
  float key_visibility;
} facelab_sample;

typedef struct facelab_sample_derivatives {
  float d_uv[FACELAB_SAMPLE_MAX_RESIDUALS][2];
  float d_x[FACELAB_SAMPLE_MAX_RESIDUALS][3];
  float d_n[FACELAB_SAMPLE_MAX_RESIDUALS][3];
  float d_albedo[FACELAB_SAMPLE_MAX_RESIDUALS][3];
  float d_light[FACELAB_SAMPLE_MAX_RESIDUALS][FACELAB_SAMPLE_LIGHT];
  /* ABI 1.3: ∂r/∂s along the actor's specular scale s (`specular` above). The engine sets it to 0 before the
   * call, so that a term that does not shade with the lobe leaves it alone. */
  float d_specular[FACELAB_SAMPLE_MAX_RESIDUALS];
  /* ABI 1.4: ∂r/∂K along the key's radiance and ∂r/∂d along its direction (the engine projects it on the
   * direction's tangents). Set to 0 by the engine before the call. */
  float d_key_radiance[FACELAB_SAMPLE_MAX_RESIDUALS][3];
  float d_key_direction[FACELAB_SAMPLE_MAX_RESIDUALS][3];
} facelab_sample_derivatives;

/* The engine's image model (DESIGN.md §5, docs/design.md §5) weighs its white specular lobe by Schlick's Fresnel
 * reflectance of a dielectric with skin's F₀ (refractive index about 1.5): F(c) = F₀ + (1 − F₀)(1 − c)⁵ at
 * c = n·v clamped to [0, 1]. Returns F and writes ∂F/∂(n·v) (0 where clamped): one definition for the renderer
 * and the terms that shade as it does. */
#define FACELAB_SKIN_F0 0.04f
FACELAB_SAMPLE_FN float facelab_skin_fresnel(float nv, float* derivative) {
  const float c = nv < 0.0f ? 0.0f : (nv > 1.0f ? 1.0f : nv);
  const float g = 1.0f - c, g2 = g * g;
  *derivative = nv > 0.0f && nv < 1.0f ? -5.0f * (1.0f - FACELAB_SKIN_F0) * (g2 * g2) : 0.0f;
  return FACELAB_SKIN_F0 + (1.0f - FACELAB_SKIN_F0) * (g2 * g2 * g);
}

#endif
