/* A landmark plugin for the host's tests, in plain C as a third-party plugin would be. One source builds
 * every variant (see ../CMakeLists.txt): a good one and the broken ones the host must refuse.
 *   TEST_DETECTOR_NAME   the registered name (default "test_good")
 *   TEST_ABI_MAJOR       the ABI major it claims
 *   TEST_NO_REGISTER     no facelab_plugin_register (the name is misspelt)
 *   TEST_REGISTER_FAILS  facelab_plugin_register registers, then reports an error
 *   TEST_STRUCT_SIZE     the descriptor's struct_size (offsetof set_frame: an ABI 1.0 plugin)
 * Behaviour: detect returns max(1, frame) boxes (frame from set_frame), box i = [i, i, i + 10, i + 20] with
 * score 0.5; predict returns the box's corners (4 points) with confidence 0.25 and presence = score, or
 * `previous` + 1 in tracking mode; model_id echoes the config's "path" (else "none"). A config containing
 * "fail_create" or "fail_detect" makes that call fail. */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "facelab/plugin/landmarks.h"

#ifndef TEST_DETECTOR_NAME
#define TEST_DETECTOR_NAME "test_good"
#endif
#ifndef TEST_ABI_MAJOR
#define TEST_ABI_MAJOR FACELAB_PLUGIN_ABI_MAJOR
#endif
#ifndef TEST_STRUCT_SIZE
#define TEST_STRUCT_SIZE sizeof(facelab_landmark_detector)
#endif

typedef struct instance {
  const facelab_host_api* host;
  int frame;
  int fail_detect;
  char path[1024];
} instance;

static int create(const facelab_host_api* host, const char* config, void** out) {
  const char* key = strstr(config, "\"path\":\"");
  instance* self;
  if (strstr(config, "fail_create")) {
    host->set_error(host->host, "asked to fail in create");
    return FACELAB_ERROR;
  }
  self = (instance*)calloc(1, sizeof(instance));
  if (!self) return FACELAB_ERROR;
  self->host = host;
  self->fail_detect = strstr(config, "fail_detect") != NULL;
  strcpy(self->path, "none");
  if (key) {
    const char* start = key + strlen("\"path\":\"");
    const char* end = strchr(start, '"');
    size_t n = end ? (size_t)(end - start) : 0;
    if (n >= sizeof(self->path)) n = sizeof(self->path) - 1;
    memcpy(self->path, start, n);
    self->path[n] = '\0';
  }
  host->log(host->host, FACELAB_LOG_WARNING, "created");
  *out = self;
  return FACELAB_OK;
}

static void destroy(void* self) { free(self); }

static const char* model_id(void* self) { return ((instance*)self)->path; }

static int set_frame(void* self, int32_t frame) {
  ((instance*)self)->frame = frame;
  return FACELAB_OK;
}

static int detect(void* p, const facelab_image* image, facelab_box* boxes, uint32_t capacity) {
  instance* self = (instance*)p;
  uint32_t count = self->frame > 1 ? (uint32_t)self->frame : 1u, i;
  if (self->fail_detect) {
    self->host->set_error(self->host->host, "asked to fail in detect");
    return FACELAB_ERROR;
  }
  for (i = 0; i < count && i < capacity; ++i) {
    facelab_box b = {(float)i, (float)i, (float)i + 10.0f, (float)i + 20.0f, 0.5f};
    boxes[i] = b;
  }
  (void)image;
  return count > capacity ? FACELAB_TRUNCATED : (int)count;
}

static int predict(void* p, const facelab_image* image, const facelab_box* box, const float* previous,
                   float* points, float* confidence, float* presence) {
  const float corners[8] = {box->x0, box->y0, box->x1, box->y0, box->x1, box->y1, box->x0, box->y1};
  int i;
  for (i = 0; i < 8; ++i) points[i] = previous ? previous[i] + 1.0f : corners[i];
  for (i = 0; i < 4; ++i) confidence[i] = 0.25f;
  if (presence) *presence = box->score;
  (void)p;
  (void)image;
  return FACELAB_OK;
}

static const facelab_landmark_detector detector = {
    TEST_STRUCT_SIZE, TEST_DETECTOR_NAME, "0.1.0", "test4", 4, 2, "corners of the box",
    create, destroy, model_id, detect, predict, set_frame};

FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return (TEST_ABI_MAJOR << 16) | 9u; }

/* TEST_NO_REGISTER misspells the entry point, as a plugin author might. */
#ifdef TEST_NO_REGISTER
#define TEST_REGISTER_FUNCTION facelab_plugin_registr
#else
#define TEST_REGISTER_FUNCTION facelab_plugin_register
#endif

FACELAB_PLUGIN_EXPORT int TEST_REGISTER_FUNCTION(const facelab_host_api* host, facelab_registry* registry) {
  const int status = host->register_landmark_detector(registry, &detector);
#ifdef TEST_REGISTER_FAILS
  /* After a successful registration: the host must drop it with the library. */
  host->set_error(host->host, "no licence server");
  (void)status;
  return FACELAB_ERROR;
#else
  return status;
#endif
}
