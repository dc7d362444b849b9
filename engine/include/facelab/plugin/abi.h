/* FaceLab plugin ABI (DESIGN.md §7), modelled on OpenFX: a plugin is a shared library exporting
 *   uint32_t facelab_plugin_abi_version(void);    (major << 16) | minor; another major is refused
 *   int      facelab_plugin_register(const facelab_host_api* host, facelab_registry* registry);
 * Pure C: no C++ types, exceptions or allocations cross this boundary. The host owns every buffer it
 * passes; every plugin call returns a facelab_status (or a count >= 0) and reports error text through
 * host->set_error. Minor versions only append fields; each side checks struct_size before touching one. */
#ifndef FACELAB_PLUGIN_ABI_H
#define FACELAB_PLUGIN_ABI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FACELAB_PLUGIN_ABI_MAJOR 1u
#define FACELAB_PLUGIN_ABI_MINOR 4u
#define FACELAB_PLUGIN_ABI_VERSION ((FACELAB_PLUGIN_ABI_MAJOR << 16) | FACELAB_PLUGIN_ABI_MINOR)

#if defined(_WIN32)
#define FACELAB_PLUGIN_EXPORT __declspec(dllexport)
#else
#define FACELAB_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

typedef enum facelab_status {
  FACELAB_OK = 0,
  FACELAB_ERROR = -1,         /* failed; the text went to host->set_error */
  FACELAB_TRUNCATED = -2,     /* more results than the host's array holds; the array is filled */
  FACELAB_BAD_ARGUMENT = -3,  /* a null pointer, a bad size, an unknown config key value */
  FACELAB_UNSUPPORTED = -4    /* the plugin does not offer this call */
} facelab_status;

typedef enum facelab_log_level {
  FACELAB_LOG_DEBUG = 0,
  FACELAB_LOG_INFO = 1,
  FACELAB_LOG_WARNING = 2,
  FACELAB_LOG_ERROR = 3
} facelab_log_level;

/* Opaque to plugins: where registrations go. */
typedef struct facelab_registry facelab_registry;

struct facelab_landmark_detector; /* plugin/landmarks.h */
struct facelab_loss_term;         /* plugin/loss.h */

/* Host services, a versioned table. `host` is passed back to every callback. */
typedef struct facelab_host_api {
  uint32_t struct_size; /* sizeof(facelab_host_api) as the host was built */
  uint32_t abi_version; /* FACELAB_PLUGIN_ABI_VERSION of the host */
  void* host;

  /* One line of log text, prefixed by the host with the plugin's name. */
  void (*log)(void* host, int level, const char* message);
  /* The error text of the call in progress on this thread (the host keeps it per thread). */
  void (*set_error)(void* host, const char* message);
  /* Resolves a data file shipped with FaceLab (e.g. "models/mediapipe/face_landmarks_detector.onnx")
   * against $FACELAB_DATA_PATH, then the executable's ../share/facelab, then the source tree's data/.
   * Writes the absolute path (NUL-terminated) and returns its length, FACELAB_TRUNCATED when `capacity`
   * is too small, or FACELAB_ERROR when no such file exists. */
  int (*find_data_file)(void* host, const char* relative, char* path, uint32_t capacity);

  /* Registration, valid during facelab_plugin_register only. The descriptor must stay valid for the life
   * of the process (a static object): libraries stay loaded. */
  int (*register_landmark_detector)(facelab_registry* registry,
                                    const struct facelab_landmark_detector* detector);

  /* ABI 1.2 (check struct_size before calling): registers a loss term (plugin/loss.h), with the same rules as
   * a detector's descriptor. */
  int (*register_loss_term)(facelab_registry* registry, const struct facelab_loss_term* term);
} facelab_host_api;

typedef uint32_t (*facelab_plugin_abi_version_fn)(void);
typedef int (*facelab_plugin_register_fn)(const facelab_host_api* host, facelab_registry* registry);

#ifdef __cplusplus
}
#endif

#endif
