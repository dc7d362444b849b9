/* example: the loss-term plugin of docs/plugins.md, built against the installed SDK:
     find_package(FaceLab CONFIG)  →  FaceLab::plugin_abi, facelab_embed_loss_source()
   A device term: the engine compiles example_sample.h's text into its linearisation kernel and chains the
   per-sample derivatives to the parameters; the same function, compiled here, is the host twin. */
#include <stddef.h>
#include <stdlib.h>

#include "facelab/plugin/loss.h"
/* After loss.h: the per-sample function uses its types and macros (the engine prepends them on the device). */
#include "example_sample.h"

extern const char facelab_loss_source[]; /* example_sample.h's text, from facelab_embed_loss_source */

typedef struct example_instance {
  int unused;
} example_instance;

static int create(const facelab_host_api* host, const char* config_json, void** instance) {
  (void)host;
  (void)config_json;
  *instance = calloc(1, sizeof(example_instance));
  return *instance ? FACELAB_OK : FACELAB_ERROR;
}

static void destroy(void* instance) { free(instance); }

static const char* device_source(void* instance) {
  (void)instance;
  return facelab_loss_source;
}

static int host_sample(const facelab_sample* s, const float* params, float* residuals, facelab_sample_derivatives* d) {
  return example_sample(s, params, residuals, d);
}

static const char* const kConfigKeys[] = {"weight: λ (1)", "robust: {kind, scale} on the luminance residual", NULL};

static const facelab_loss_term kTerm = {sizeof(facelab_loss_term),
                                        "example",
                                        "1.0.0",
                                        "luminance of the plate against the rig's shading (the guide's example)",
                                        FACELAB_LOSS_DEVICE,
                                        FACELAB_BLOCK_POSE | FACELAB_BLOCK_WEIGHTS | FACELAB_BLOCK_LIGHT |
                                            FACELAB_BLOCK_ALBEDO | FACELAB_BLOCK_IDENTITY,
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
  if (host->struct_size < offsetof(facelab_host_api, register_loss_term) + sizeof(host->register_loss_term) ||
      !host->register_loss_term) {
    host->set_error(host->host, "example needs a host of plugin ABI 1.2 or newer");
    return FACELAB_ERROR;
  }
  return host->register_loss_term(registry, &kTerm);
}
