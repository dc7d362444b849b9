/* Test loss plugins, one library per variant (tests/solve/CMakeLists.txt): a photometric term whose per-sample
   derivative along the plate is deliberately wrong (the gradient check must flag it), one whose device source
   does not compile, one built for another ABI major, and one without facelab_plugin_register. */
#include <stddef.h>
#include <stdlib.h>

#include "facelab/plugin/loss.h"

#ifndef TEST_ABI_MAJOR
#define TEST_ABI_MAJOR FACELAB_PLUGIN_ABI_MAJOR
#endif

/* The photometric residual with ∂r/∂(u, v) halved: what a term author gets wrong when a derivative misses a
   factor. Its text is the device source too (kept in one macro so both sides are the same function). */
#define TEST_SAMPLE_SOURCE(QUOTE)                                                                              \
  QUOTE(FACELAB_SAMPLE_FN int test_wrong_sample(const facelab_sample* s, FACELAB_SAMPLE_PARAMS const float* p,   \
                                                float* r, facelab_sample_derivatives* d) {                    \
    for (int c = 0; c < 3; ++c) {                                                                              \
      float e = 0.0f;                                                                                          \
      for (int k = 0; k < 9; ++k) e = e + s->light[3 * k + c] * s->sh[k];                                      \
      r[c] = s->plate[c] - s->albedo[c] * e;                                                                   \
      d->d_uv[c][0] = 0.5f * s->plate_du[c];                                                                   \
      d->d_uv[c][1] = 0.5f * s->plate_dv[c];                                                                   \
      for (int j = 0; j < 3; ++j) {                                                                            \
        float dn = 0.0f;                                                                                       \
        for (int k = 0; k < 9; ++k) dn = dn + s->light[3 * k + c] * s->sh_dn[9 * j + k];                      \
        d->d_n[c][j] = -s->albedo[c] * dn;                                                                     \
        d->d_x[c][j] = 0.0f;                                                                                   \
        d->d_albedo[c][j] = j == c ? -e : 0.0f;                                                                \
      }                                                                                                        \
      for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) d->d_light[c][i] = 0.0f;                                  \
      for (int k = 0; k < 9; ++k) d->d_light[c][3 * k + c] = -s->albedo[c] * s->sh[k];                         \
    }                                                                                                          \
    return 3;                                                                                                  \
  })
#define TEST_AS_CODE(...) __VA_ARGS__
#define TEST_AS_TEXT(...) #__VA_ARGS__
TEST_SAMPLE_SOURCE(TEST_AS_CODE)

#ifndef TEST_NO_REGISTER
#ifdef TEST_BROKEN_SOURCE
static const char kSource[] = "this is not OpenCL C;";
#else
static const char kSource[] = TEST_SAMPLE_SOURCE(TEST_AS_TEXT);
#endif

static int create(const facelab_host_api* host, const char* config, void** instance) {
  (void)host;
  (void)config;
  *instance = malloc(1);
  return *instance ? FACELAB_OK : FACELAB_ERROR;
}
static void destroy(void* instance) { free(instance); }
static const char* source(void* instance) {
  (void)instance;
  return kSource;
}
static int host_sample(const facelab_sample* s, const float* p, float* r, facelab_sample_derivatives* d) {
  return test_wrong_sample(s, p, r, d);
}

static const facelab_loss_term kTerm = {sizeof(facelab_loss_term), "test_wrong", "0.1.0", "test term",
                                        FACELAB_LOSS_DEVICE, FACELAB_BLOCK_POSE | FACELAB_BLOCK_WEIGHTS | FACELAB_BLOCK_LIGHT,
                                        NULL, create, destroy, source, host_sample, NULL, NULL, NULL};

#endif

FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) {
  return ((uint32_t)TEST_ABI_MAJOR << 16) | FACELAB_PLUGIN_ABI_MINOR;
}

#ifndef TEST_NO_REGISTER
FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host, facelab_registry* registry) {
  return host->register_loss_term(registry, &kTerm);
}
#endif
