/* The image model at one surface sample (DESIGN.md §5, docs/design.md §5), written once for shade.cl, its C++ twin
   and the solver's photometric samples: per-vertex position, albedo and normal interpolated with the visibility
   buffer's perspective-correct barycentrics, the normal normalised, then
     c = a ⊙ (Σ_k L_k Y_k(n) + V · K · max(0, n·d)) + s · F(n·v) · Σ_k L_k Ŷ_k(r),
   SH diffuse shading, a key light (facelab/key_light.h: direction d, radiance K, the sample's visibility V toward
   it, 0 in its cast shadow) and a white specular lobe: the SH light's radiance along the mirrored view
   r = 2(n·v)n − v (Ŷ_k = (π/Â_l) Y_k, shared/sh.h), weighted by skin's Fresnel F (facelab_skin_fresnel) and the
   actor's scale s (1: skin's; 0: the Lambertian model). v = −x/|x| looks from the point x to the camera. The key
   has no lobe of its own: a directional light's mirror image is a point, which no band-limited lobe holds. */
#ifndef FACELAB_SHARED_SHADING_H
#define FACELAB_SHARED_SHADING_H

#include "facelab/plugin/loss_sample.h"
#include "shared/portable.h"
#include "shared/sh.h"

#ifdef __OPENCL_VERSION__
#define FL_SQRT sqrt
#else
#include <math.h>
#define FL_SQRT sqrtf
#endif

/* (b0, b1, b2) from the visibility buffer's (b1, b2). */
FL_FN void fl_barycentric_weights(float b1, float b2, float* w) {
  w[0] = (1.0f - b1) - b2;
  w[1] = b1;
  w[2] = b2;
}

/* out = w0·attribute[v0] + w1·attribute[v1] + w2·attribute[v2] for an attribute of 3 floats per vertex. */
FL_FN void fl_interpolate3(FL_GLOBAL const float* attribute, const int* vertices, const float* w, float* out) {
  for (int c = 0; c < 3; ++c)
    out[c] = (w[0] * attribute[3 * vertices[0] + c] + w[1] * attribute[3 * vertices[1] + c]) +
             w[2] * attribute[3 * vertices[2] + c];
}

/* n / |n|; the zero vector (a vertex on no triangle) stays zero rather than becoming NaN. */
FL_FN void fl_normalise3(float* n) {
  const float length = FL_SQRT((n[0] * n[0] + n[1] * n[1]) + n[2] * n[2]);
  if (length > 0.0f) {
    const float inverse = 1.0f / length;
    n[0] = n[0] * inverse;
    n[1] = n[1] * inverse;
    n[2] = n[2] * inverse;
  }
}

/* v = −x/|x| and the view mirrored about the unit normal n, r = 2(n·v)n − v. Returns n·v. */
FL_FN float fl_view_reflection(const float* x, const float* n, float* view, float* reflection) {
  const float distance = FL_SQRT((x[0] * x[0] + x[1] * x[1]) + x[2] * x[2]);
  for (int c = 0; c < 3; ++c) view[c] = -x[c] / distance;
  const float nv = (n[0] * view[0] + n[1] * view[1]) + n[2] * view[2];
  for (int c = 0; c < 3; ++c) reflection[c] = 2.0f * nv * n[c] - view[c];
  return nv;
}

/* The key light as the kernels take it: direction d (unit, toward the light), then radiance K (RGB). */
#define FL_KEY_FLOATS 6

/* max(0, n·d) of the key light `key` at unit normal n: its irradiance/π per unit of radiance, unshadowed. */
FL_FN float fl_key_cosine(const float* key, const float* n) {
  const float c = (n[0] * key[0] + n[1] * key[1]) + n[2] * key[2];
  return c > 0.0f ? c : 0.0f;
}

/* The colour at camera-space point x with unit normal n, albedo, light as in shared/sh.h (27 floats), the key
   light (FL_KEY_FLOATS) and the point's visibility toward it, and the actor's specular scale. */
FL_FN void fl_shade(const float* albedo, const float* x, const float* n, const float* light, const float* key,
                    float key_visibility, float specular, float* rgb) {
  float irradiance[3], radiance[3], view[3], reflection[3], derivative;
  fl_sh_irradiance(light, n, irradiance);
  const float key_cosine = key_visibility * fl_key_cosine(key, n);
  for (int c = 0; c < 3; ++c) irradiance[c] = irradiance[c] + key[3 + c] * key_cosine;
  const float nv = fl_view_reflection(x, n, view, reflection);
  fl_sh_radiance(light, reflection, radiance);
  const float weight = specular * facelab_skin_fresnel(nv, &derivative);
  for (int c = 0; c < 3; ++c) rgb[c] = albedo[c] * irradiance[c] + weight * radiance[c];
}

/* The colour of the sample (b1, b2) of the triangle with vertex ids `vertices`. */
FL_FN void fl_shade_sample(const int* vertices, float b1, float b2, FL_GLOBAL const float* positions,
                           FL_GLOBAL const float* normals, FL_GLOBAL const float* albedo, const float* light,
                           const float* key, float key_visibility, float specular, float* rgb) {
  float w[3], a[3], x[3], n[3];
  fl_barycentric_weights(b1, b2, w);
  fl_interpolate3(albedo, vertices, w, a);
  fl_interpolate3(positions, vertices, w, x);
  fl_interpolate3(normals, vertices, w, n);
  fl_normalise3(n);
  fl_shade(a, x, n, light, key, key_visibility, specular, rgb);
}

#endif
