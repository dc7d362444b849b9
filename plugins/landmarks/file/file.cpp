// file: landmarks produced elsewhere (rotoscope, matchmove, another run of facelab_batch landmarks) behind
// the landmark plugin ABI. Reads facelab.landmarks/1 JSON or the CSV of docs/plugins.md through the engine's
// own reader, so it accepts exactly what `facelab_batch landmarks` writes. It looks results up by plate
// frame number, which the host gives through set_frame (ABI 1.1).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facelab/landmarks_file.h"
#include "facelab/plugin/landmarks.h"
#include "sha256.h"

namespace {

struct Instance {
  const facelab_host_api* host = nullptr;
  const facelab_landmark_detector* descriptor = nullptr;
  std::string path;
  std::string sha256;
  facelab::LandmarkFile landmarks;
  std::optional<int> frame;
};

int fail(const facelab_host_api* host, const std::string& message, int status = FACELAB_ERROR) {
  host->set_error(host->host, message.c_str());
  return status;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

int create_for(const facelab_landmark_detector* descriptor, const facelab_host_api* host, const char* config_json,
               void** instance) {
  if (!host || !instance) return FACELAB_BAD_ARGUMENT;
  try {
    const auto config = nlohmann::json::parse(config_json ? config_json : "{}");
    if (!config.is_object() || !config.contains("path") || !config["path"].is_string())
      return fail(host, "config key 'path': expected the landmark file (.json or .csv)", FACELAB_BAD_ARGUMENT);
    for (const auto& [key, value] : config.items())
      if (key != "path" && key != "plugin")
        host->log(host->host, FACELAB_LOG_WARNING, ("unknown config key '" + key + "' ignored").c_str());
    auto self = std::make_unique<Instance>();
    self->host = host;
    self->descriptor = descriptor;
    self->path = config["path"].get<std::string>();
    const int points = static_cast<int>(descriptor->point_count), dims = static_cast<int>(descriptor->dimensions);
    if (ends_with(self->path, ".csv")) {
      self->landmarks = facelab::read_landmarks_csv(self->path, descriptor->layout, points, dims);
    } else {
      self->landmarks = facelab::read_landmarks_file(self->path);
      const auto& l = self->landmarks;
      if (l.layout != descriptor->layout || (!l.frames.empty() && (l.point_count != points || l.dimensions != dims)))
        return fail(host, self->path + " holds " + l.layout + " landmarks (" + std::to_string(l.point_count) +
                              " points, " + std::to_string(l.dimensions) + "D); plugin '" + descriptor->name +
                              "' reads " + descriptor->layout + " (" + std::to_string(points) + " points, " +
                              std::to_string(dims) + "D)");
    }
    self->sha256 = facelab::plugin_support::sha256_file(self->path);
    *instance = self.release();
    return FACELAB_OK;
  } catch (const std::exception& e) {
    return fail(host, e.what());
  }
}

void destroy(void* instance) { delete static_cast<Instance*>(instance); }

const char* model_id(void* instance) { return static_cast<Instance*>(instance)->sha256.c_str(); }

int set_frame(void* instance, int32_t frame) {
  static_cast<Instance*>(instance)->frame = frame;
  return FACELAB_OK;
}

// The faces of the current frame, after checking that the image is the one the file describes.
int current_faces(Instance& self, const facelab_image* image, const std::vector<facelab::FaceLandmarks>** faces) {
  if (!image) return fail(self.host, "no image", FACELAB_BAD_ARGUMENT);
  if (!self.frame)
    return fail(self.host, "no frame number: the host must call set_frame (plugin ABI 1.1) before detect/predict",
                FACELAB_BAD_ARGUMENT);
  const auto& size = self.landmarks.image_size;
  if (size[0] > 0 && (static_cast<int>(image->width) != size[0] || static_cast<int>(image->height) != size[1]))
    return fail(self.host, self.path + " holds positions in " + std::to_string(size[0]) + "x" +
                               std::to_string(size[1]) + " images, this image is " + std::to_string(image->width) +
                               "x" + std::to_string(image->height));
  static const std::vector<facelab::FaceLandmarks> none;
  const facelab::LandmarkFrame* f = self.landmarks.find(*self.frame);
  *faces = f ? &f->faces : &none;
  return FACELAB_OK;
}

int detect(void* instance, const facelab_image* image, facelab_box* boxes, uint32_t capacity) {
  auto& self = *static_cast<Instance*>(instance);
  const std::vector<facelab::FaceLandmarks>* faces = nullptr;
  if (const int status = current_faces(self, image, &faces); status != FACELAB_OK) return status;
  const uint32_t n = std::min<uint32_t>(capacity, static_cast<uint32_t>(faces->size()));
  for (uint32_t i = 0; i < n; ++i) {
    const auto& face = (*faces)[i];
    boxes[i] = {static_cast<float>(face.box[0]), static_cast<float>(face.box[1]), static_cast<float>(face.box[2]),
                static_cast<float>(face.box[3]), static_cast<float>(face.presence.value_or(1.0))};
  }
  return faces->size() > capacity ? FACELAB_TRUNCATED : static_cast<int>(n);
}

double overlap(const facelab_box& a, const std::array<double, 4>& b) {
  const double w = std::min<double>(a.x1, b[2]) - std::max<double>(a.x0, b[0]);
  const double h = std::min<double>(a.y1, b[3]) - std::max<double>(a.y0, b[1]);
  if (w <= 0 || h <= 0) return 0;
  const double inter = w * h;
  return inter / ((a.x1 - a.x0) * (a.y1 - a.y0) + (b[2] - b[0]) * (b[3] - b[1]) - inter);
}

// The file's face that overlaps `box` most; a box over none of them gets no points and presence 0.
int predict(void* instance, const facelab_image* image, const facelab_box* box, const float*, float* points,
            float* confidence, float* presence) {
  auto& self = *static_cast<Instance*>(instance);
  if (!box || !points || !confidence) return fail(self.host, "no box or output array", FACELAB_BAD_ARGUMENT);
  const std::vector<facelab::FaceLandmarks>* faces = nullptr;
  if (const int status = current_faces(self, image, &faces); status != FACELAB_OK) return status;
  const facelab::FaceLandmarks* best = nullptr;
  double best_overlap = 0;
  for (const auto& face : *faces) {
    const double o = overlap(*box, face.box);
    if (o > best_overlap) best_overlap = o, best = &face;
  }
  const std::size_t n = self.descriptor->point_count, values = n * self.descriptor->dimensions;
  if (!best) {
    std::fill(points, points + values, std::numeric_limits<float>::quiet_NaN());
    std::fill(confidence, confidence + n, 0.0f);
    if (presence) *presence = 0.0f;
    return FACELAB_OK;
  }
  for (std::size_t i = 0; i < values; ++i) points[i] = static_cast<float>(best->points[i]);
  for (std::size_t i = 0; i < n; ++i) confidence[i] = static_cast<float>(best->confidence[i]);
  if (presence && best->presence) *presence = static_cast<float>(*best->presence);
  return FACELAB_OK;
}

extern const facelab_landmark_detector kIbug68;
extern const facelab_landmark_detector kMediapipe478;

int create_ibug68(const facelab_host_api* host, const char* config, void** instance) {
  return create_for(&kIbug68, host, config, instance);
}
int create_mediapipe478(const facelab_host_api* host, const char* config, void** instance) {
  return create_for(&kMediapipe478, host, config, instance);
}

// One registration per layout: a descriptor declares its layout and point count.
const facelab_landmark_detector kIbug68 = {
    sizeof(facelab_landmark_detector), "file", "1.0.0", "ibug68", 68, 2,
    "iBUG 68-point landmarks read from a facelab.landmarks/1 JSON or CSV file (config 'path')",
    create_ibug68, destroy, model_id, detect, predict, set_frame,
};
const facelab_landmark_detector kMediapipe478 = {
    sizeof(facelab_landmark_detector), "file_mediapipe478", "1.0.0", "mediapipe478", 478, 3,
    "MediaPipe 478-point landmarks read from a facelab.landmarks/1 JSON or CSV file (config 'path')",
    create_mediapipe478, destroy, model_id, detect, predict, set_frame,
};

}  // namespace

extern "C" FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return FACELAB_PLUGIN_ABI_VERSION; }

extern "C" FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host,
                                                             facelab_registry* registry) {
  const int status = host->register_landmark_detector(registry, &kIbug68);
  return status != FACELAB_OK ? status : host->register_landmark_detector(registry, &kMediapipe478);
}
