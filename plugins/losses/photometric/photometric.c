/* photometric: the dense image term of the solve (DESIGN.md §5, §6), a device loss term whose per-sample
   function is photometric_sample.h. Robustness (Huber or Cauchy through IRLS weights) and its weight are the
   policy's `robust` and `weight`, applied by the engine. */
#include <stddef.h>
#include <stdlib.h>

#include "facelab/plugin/loss.h"
#include "photometric_sample.h"

extern const char facelab_loss_source[];

/* The term has no state of its own; an instance exists so that the host's life cycle is the same for all. */
typedef struct photometric_instance {
  int unused;
} photometric_instance;

static int create(const facelab_host_api* host, const char* config_json, void** instance) {
  (void)host;
  (void)config_json;
  *instance = calloc(1, sizeof(photometric_instance));
  return *instance ? FACELAB_OK : FACELAB_ERROR;
}

static void destroy(void* instance) { free(instance); }

static const char* device_source(void* instance) {
  (void)instance;
  return facelab_loss_source;
}

static int host_sample(const facelab_sample* s, const float* params, float* residuals, facelab_sample_derivatives* d) {
  return photometric_sample(s, params, residuals, d);
}

static const char* const kConfigKeys[] = {
    "weight: λ of the term (1)", "robust: {kind: none | huber | cauchy, scale} on each channel's residual", NULL};

static const facelab_loss_term kTerm = {
    sizeof(facelab_loss_term),
    "photometric",
    "1.2.0",
    "the plate against the rig's shading (SH diffuse, the key light with its cast shadows and the actor's "
    "specular lobe) at the visibility buffer's surface samples, per RGB channel",
    FACELAB_LOSS_DEVICE,
    FACELAB_BLOCK_POSE | FACELAB_BLOCK_WEIGHTS | FACELAB_BLOCK_LIGHT | FACELAB_BLOCK_ALBEDO | FACELAB_BLOCK_IDENTITY |
        FACELAB_BLOCK_SPECULAR | FACELAB_BLOCK_KEY,
    kConfigKeys,
    create,
    destroy,
    device_source,
    host_sample,
    NULL,
    NULL,
    NULL};

FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return FACELAB_PLUGIN_ABI_VERSION; }

FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host, facelab_registry* registry) {
  if (host->abi_version < FACELAB_PLUGIN_ABI_VERSION ||
      host->struct_size < offsetof(facelab_host_api, register_loss_term) + sizeof(host->register_loss_term) ||
      !host->register_loss_term) {
    host->set_error(host->host,
                    "photometric needs a host of plugin ABI 1.4 or newer (facelab_sample's key light)");
    return FACELAB_ERROR;
  }
  return host->register_loss_term(registry, &kTerm);
}
