/* The image model at one surface sample (DESIGN.md §5), written once for shade.cl, its C++ twin and the
   solver's photometric samples: per-vertex albedo and normal interpolated with the visibility buffer's
   perspective-correct barycentrics, the normal normalised, then c = a ⊙ Σ_k L_k Y_k(n). */
#ifndef FACELAB_SHARED_SHADING_H
#define FACELAB_SHARED_SHADING_H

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

/* rgb = albedo ⊙ irradiance(n) for a unit normal n and light as in shared/sh.h (27 floats). */
FL_FN void fl_shade(const float* albedo, const float* n, const float* light, float* rgb) {
  float irradiance[3];
  fl_sh_irradiance(light, n, irradiance);
  for (int c = 0; c < 3; ++c) rgb[c] = albedo[c] * irradiance[c];
}

/* The colour of the sample (b1, b2) of the triangle with vertex ids `vertices`. */
FL_FN void fl_shade_sample(const int* vertices, float b1, float b2, FL_GLOBAL const float* normals,
                           FL_GLOBAL const float* albedo, const float* light, float* rgb) {
  float w[3], a[3], n[3];
  fl_barycentric_weights(b1, b2, w);
  fl_interpolate3(albedo, vertices, w, a);
  fl_interpolate3(normals, vertices, w, n);
  fl_normalise3(n);
  fl_shade(a, n, light, rgb);
}

#endif
