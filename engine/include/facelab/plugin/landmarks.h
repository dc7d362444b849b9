/* Landmark plugins (DESIGN.md §7): face detection and landmark prediction for a named layout ("ibug68",
 * "mediapipe478", ...). Images are host-owned 8-bit display sRGB, top row first, valid during the call.
 * Positions are continuous pixel coordinates (pixel (i, j)'s centre is (i + 0.5, j + 0.5); DESIGN.md §4):
 * a plugin wrapping OpenCV or dlib adds 0.5 to integer pixel centres at this boundary.
 * An instance is used by one thread at a time; several instances may run in parallel. */
#ifndef FACELAB_PLUGIN_LANDMARKS_H
#define FACELAB_PLUGIN_LANDMARKS_H

#include "facelab/plugin/abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct facelab_image {
  uint32_t width, height;
  uint32_t row_stride; /* bytes from one row to the next (>= 3 * width) */
  const uint8_t* rgb;  /* interleaved R, G, B */
} facelab_image;

typedef struct facelab_box {
  float x0, y0, x1, y1; /* continuous pixel coordinates, x0 < x1, y0 < y1 */
  float score;          /* detector confidence in [0, 1]; 1 when unknown */
} facelab_box;

typedef struct facelab_landmark_detector {
  uint32_t struct_size; /* sizeof(facelab_landmark_detector) as the plugin was built */
  const char* name;     /* "dlib68": what shot.json's actors[].landmarks.plugin names */
  const char* version;  /* the plugin's own version, "1.0.0" */
  const char* layout;   /* "ibug68", "mediapipe478", ... */
  uint32_t point_count;
  uint32_t dimensions;  /* 2: (u, v); 3: (u, v, z) with z relative depth in pixels, positive away */
  const char* description;

  /* `config_json` is the actor's `landmarks` object as JSON text (may be "{}"). A relative string under
   * the key "path" has been made absolute by the host (against the folder of the file that gave the
   * config: shot.json); other relative paths are the plugin's to resolve, e.g. with find_data_file. */
  int (*create)(const facelab_host_api* host, const char* config_json, void** instance);
  void (*destroy)(void* instance);

  /* A NUL-terminated identity of the models in use (e.g. their sha256), owned by the instance. */
  const char* (*model_id)(void* instance);

  /* Face boxes in `image`, best first. Returns the count (>= 0), FACELAB_TRUNCATED when there were more
   * than `capacity` (the array then holds the best `capacity`), or an error status. */
  int (*detect)(void* instance, const facelab_image* image, facelab_box* boxes, uint32_t capacity);

  /* Landmarks of the face in `box`. `previous` (nullable) holds point_count × dimensions floats of this
   * face on the previous frame (tracking mode: the plugin may crop from them instead of the box).
   * Writes point_count × dimensions floats to `points`, point_count confidences in [0, 1] to
   * `confidence` (0 for a point it could not place), and, when `presence` is not null, the probability
   * that a face is there at all. Returns FACELAB_OK or an error status. */
  int (*predict)(void* instance, const facelab_image* image, const facelab_box* box, const float* previous,
                 float* points, float* confidence, float* presence);

  /* ABI 1.1 (read it only when struct_size covers it; may be null): the plate frame number of the image
   * that the following detect/predict calls get, called before each frame's first call. Plugins that
   * look results up rather than compute them (the `file` plugin) need it; detectors leave it null. */
  int (*set_frame)(void* instance, int32_t frame);
} facelab_landmark_detector;

#ifdef __cplusplus
}
#endif

#endif
