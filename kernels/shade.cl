/* SH and key-light shading of a visibility buffer (DESIGN.md §5): one work-item per pixel of the region, colour from
   shared/shading.h. Twin: shade_twin in engine/src/render/shading.cpp, which calls the same functions.

   pixel_triangles (−1 where empty) and pixel_barycentrics (b1, b2 per pixel) are the rasteriser's buffers;
   triangles holds 3 vertex ids per triangle id; positions and normals (camera space) and albedo 3 floats per
   vertex; light 27 floats as in shared/sh.h; key_light FL_KEY_FLOATS (shared/shading.h); key_visibility one
   float per pixel, its visibility toward the key (a ray cast on the host, which no kernel here can do), or null:
   lit everywhere (the key is off); specular the actor's scale of the specular lobe. Empty pixels get colour 0 and
   mask 0. */
#pragma OPENCL FP_CONTRACT OFF

#include "shared/shading.h"

__kernel void shade(__global const int* pixel_triangles, __global const float* pixel_barycentrics,
                    int pixel_count, __global const int* triangles, __global const float* positions,
                    __global const float* normals, __global const float* albedo,
                    __constant float* light_coefficients, __constant float* key_light,
                    __global const float* key_visibility, float specular, __global float* rgb,
                    __global float* mask) {
  const int pixel = get_global_id(0);
  if (pixel >= pixel_count) return;
  const int triangle = pixel_triangles[pixel];
  float colour[3] = {0.0f, 0.0f, 0.0f};
  if (triangle >= 0) {
    float light[3 * FL_SH_COUNT];
    for (int i = 0; i < 3 * FL_SH_COUNT; ++i) light[i] = light_coefficients[i];
    const int vertices[3] = {triangles[3 * triangle], triangles[3 * triangle + 1], triangles[3 * triangle + 2]};
    float key[FL_KEY_FLOATS];
    for (int i = 0; i < FL_KEY_FLOATS; ++i) key[i] = key_light[i];
    const float visibility = key_visibility ? key_visibility[pixel] : 1.0f;
    fl_shade_sample(vertices, pixel_barycentrics[2 * pixel], pixel_barycentrics[2 * pixel + 1], positions, normals,
                    albedo, light, key, visibility, specular, colour);
  }
  rgb[3 * pixel + 0] = colour[0];
  rgb[3 * pixel + 1] = colour[1];
  rgb[3 * pixel + 2] = colour[2];
  mask[pixel] = triangle >= 0 ? 1.0f : 0.0f;
}
