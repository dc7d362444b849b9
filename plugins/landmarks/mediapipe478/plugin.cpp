// The mediapipe478 landmark plugin: BlazeFace detection and FaceLandmarker v2's 478 points (with irises)
// behind the C ABI of facelab/plugin/landmarks.h. Exceptions stop here: each becomes FACELAB_ERROR (or
// FACELAB_BAD_ARGUMENT for a bad config) with its text handed to host->set_error.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "face_detector.h"
#include "face_mesh.h"
#include "facelab/plugin/landmarks.h"
#include "model_file.h"

namespace {
using namespace facelab::mediapipe478;

constexpr const char* kDetectorData = "models/mediapipe/face_detection_short_range.onnx";
constexpr const char* kLandmarkData = "models/mediapipe/face_landmarks_detector.onnx";

// predict() is given a box: when it is (nearly) one that detect() returned, that detection's eye keypoints
// set the crop's rotation without running the detector again.
constexpr float kSameBoxIou = 0.9f;

// Every candidate face scoring less than kSureScore is looked at again, letterboxed alone at the size where
// the network scores faces best (kPreferredInputFace px of its 128) and kept when it scores kVerifiedScore
// there, with that box (the tighter one); else when the landmark model sees a face in it (presence 0.5).
// Measured on four 1920×1080 plates of saturated colour noise holding 128 faces of 24–96 px, half of them
// blurred by σ = 2 px: the 16 false candidates scored 0.50–0.62, and 0.00–0.62 looked at again, with
// presence at most 0.04; true faces scored up to 0.98, those under 0.8 scored 0.49–0.97 looked at again.
// Presence alone would not do: it is near 0 on faces under 40 px blurred that much, which the detector
// still finds.
constexpr float kSureScore = 0.8f;
constexpr float kPreferredInputFace = 40;
constexpr float kVerifiedScore = 0.65f;
constexpr float kMinPresence = 0.5f;
constexpr float kSameFaceIou = 0.3f;

class BadConfig : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Config {
  std::string detector_model, landmark_model;  // empty: the data files shipped with FaceLab
  float min_detection_score = 0.5f;
  ScaleSearch search;
};

Config parse_config(const facelab_host_api* host, const char* text) {
  static const std::set<std::string> kKnown = {"plugin",        "path",      "detector_model", "landmark_model",
                                               "min_detection_score", "min_face_px", "tile_size", "tile_overlap"};
  const nlohmann::json json = nlohmann::json::parse(text ? text : "{}", nullptr, false);
  if (json.is_discarded() || !json.is_object()) throw BadConfig("the config is not a JSON object");
  Config config;
  for (const auto& [key, value] : json.items()) {
    if (!kKnown.count(key)) {
      host->log(host->host, FACELAB_LOG_WARNING, ("unknown config key '" + key + "' (ignored)").c_str());
    } else if (key == "detector_model" || key == "landmark_model") {
      if (!value.is_string() || value.get<std::string>().empty())
        throw BadConfig("config key '" + key + "': expected a model file path");
      (key == "detector_model" ? config.detector_model : config.landmark_model) = value.get<std::string>();
    } else if (key == "min_detection_score") {
      if (!value.is_number() || value.get<double>() < 0 || value.get<double>() > 1)
        throw BadConfig("config key 'min_detection_score': expected a number in [0, 1]");
      config.min_detection_score = value.get<float>();
    } else if (key == "min_face_px") {
      if (!value.is_number() || value.get<double>() < 4)
        throw BadConfig("config key 'min_face_px': expected a face width in pixels, at least 4");
      config.search.min_face = value.get<float>();
    } else if (key == "tile_size") {
      if (!value.is_number_integer() || value.get<long>() < FaceDetector::kInputSize || value.get<long>() > 8192)
        throw BadConfig("config key 'tile_size': expected an integer from 128 to 8192 (network input pixels)");
      config.search.tile_size = value.get<int>();
    } else if (key == "tile_overlap") {
      if (!value.is_number_integer() || value.get<long>() < 0)
        throw BadConfig("config key 'tile_overlap': expected a non-negative integer (network input pixels)");
      config.search.tile_overlap = value.get<int>();
    }
  }
  if (config.search.tile_overlap * 2 > config.search.tile_size)
    throw BadConfig("config key 'tile_overlap': at most half of 'tile_size' (" +
                    std::to_string(config.search.tile_size) + ")");
  return config;
}

// An absolute path as given; a relative one (or the default) through the host's data search path.
std::string resolve_model(const facelab_host_api* host, const std::string& configured, const char* key,
                          const char* default_data) {
  if (!configured.empty() && configured.front() == '/') return configured;
  const std::string relative = configured.empty() ? default_data : configured;
  std::vector<char> path(4096);
  int length = host->find_data_file(host->host, relative.c_str(), path.data(), uint32_t(path.size()));
  if (length == FACELAB_TRUNCATED) {
    path.resize(1 << 16);
    length = host->find_data_file(host->host, relative.c_str(), path.data(), uint32_t(path.size()));
  }
  if (length < 0)
    throw ModelError(relative + ": model file not found in FaceLab's data folders (config key '" + key +
                     "' names another file)");
  return std::string(path.data(), std::size_t(length));
}

class Instance {
 public:
  Instance(const facelab_host_api* host, const Config& config)
      : Instance(host, read_model_file(resolve_model(host, config.detector_model, "detector_model", kDetectorData)),
                 read_model_file(resolve_model(host, config.landmark_model, "landmark_model", kLandmarkData)),
                 config.min_detection_score, config.search) {}

  const facelab_host_api* host() const { return host_; }
  const std::string& model_id() const { return model_id_; }

  const std::vector<FaceDetection>& detect(const ImageView& image) {
    std::vector<FaceDetection> kept;
    for (const FaceDetection& candidate : detector_.detect_at_every_scale(image, search_, min_score_)) {
      if (candidate.score >= kSureScore) {
        kept.push_back(candidate);
        continue;
      }
      const std::optional<FaceDetection> again = look_again(image, candidate);
      if (again && again->score >= kVerifiedScore) {
        kept.push_back(*again);
        kept.back().score = std::max(again->score, candidate.score);
      } else if (mesh_.predict(image, roi_from_detection(again ? *again : candidate)).presence >= kMinPresence) {
        kept.push_back(candidate);
      }
    }
    // Two candidates of one face look again at the same place.
    detections_ = weighted_nms(std::move(kept), FaceDetector::kNmsIou);
    return detections_;
  }

  // Tracking crops from `previous` (478 × 3); otherwise the crop comes from the detection of `box`.
  FaceMesh predict(const ImageView& image, const Box& box, const float* previous) {
    if (previous) return mesh_.predict(image, roi_from_landmarks(previous));
    return mesh_.predict(image, roi_for(image, box));
  }

 private:
  Instance(const facelab_host_api* host, const ModelFile& detector, const ModelFile& landmarks, float min_score,
           const ScaleSearch& search)
      : host_(host),
        detector_(detector),
        mesh_(landmarks),
        min_score_(min_score),
        search_(search),
        model_id_("face_detection_short_range.onnx sha256:" + detector.sha256 +
                  " face_landmarks_detector.onnx sha256:" + landmarks.sha256) {}

  // The box's detection gives the eye keypoints that level the crop. A box this instance did not detect
  // (a shot's hint, another detector's) is searched for in a square of twice its size; where no face is
  // found there the crop stays upright and the presence score tells the host how that went.
  FaceRoi roi_for(const ImageView& image, const Box& box) {
    for (const FaceDetection& d : detections_)
      if (intersection_over_union(d.box, box) >= kSameBoxIou) return roi_from_detection(d);
    const Point2 c = box.centre();
    const float half = std::max(box.width(), box.height());
    for (const FaceDetection& d : detector_.detect(image, Box{c.x - half, c.y - half, c.x + half, c.y + half}, min_score_)) {
      const Point2 dc = d.box.centre();
      if (dc.x > box.x0 && dc.x < box.x1 && dc.y > box.y0 && dc.y < box.y1) return roi_from_detection(d);
    }
    return roi_from_box(box);
  }

  // The candidate letterboxed alone at the network's preferred face size: its best detection there.
  std::optional<FaceDetection> look_again(const ImageView& image, const FaceDetection& candidate) {
    const Point2 c = candidate.box.centre();
    const float half = 0.5f * FaceDetector::kInputSize / kPreferredInputFace *
                       std::max(candidate.box.width(), candidate.box.height());
    std::optional<FaceDetection> best;
    for (const FaceDetection& d : detector_.detect(image, Box{c.x - half, c.y - half, c.x + half, c.y + half}, min_score_))
      if (intersection_over_union(d.box, candidate.box) >= kSameFaceIou && (!best || d.score > best->score)) best = d;
    return best;
  }

  const facelab_host_api* host_;
  FaceDetector detector_;
  FaceMesh478 mesh_;
  float min_score_;
  ScaleSearch search_;
  std::string model_id_;
  std::vector<FaceDetection> detections_;  // of the last detect() call
};

template <typename Call>
int guarded(const facelab_host_api* host, Call&& call) {
  try {
    return call();
  } catch (const BadConfig& e) {
    host->set_error(host->host, e.what());
    return FACELAB_BAD_ARGUMENT;
  } catch (const std::exception& e) {
    host->set_error(host->host, e.what());
    return FACELAB_ERROR;
  }
}

bool valid(const facelab_image* image) {
  return image && image->rgb && image->width > 0 && image->height > 0 && image->row_stride >= 3 * image->width;
}

ImageView view(const facelab_image& image) {
  return {int(image.width), int(image.height), image.row_stride, image.rgb};
}

int create(const facelab_host_api* host, const char* config_json, void** instance) {
  if (!host || !instance) return FACELAB_BAD_ARGUMENT;
  return guarded(host, [&] {
    *instance = new Instance(host, parse_config(host, config_json));
    return FACELAB_OK;
  });
}

void destroy(void* instance) { delete static_cast<Instance*>(instance); }

const char* model_id(void* instance) { return static_cast<Instance*>(instance)->model_id().c_str(); }

int detect(void* opaque, const facelab_image* image, facelab_box* boxes, uint32_t capacity) {
  auto* instance = static_cast<Instance*>(opaque);
  if (!instance || !valid(image) || (!boxes && capacity > 0)) return FACELAB_BAD_ARGUMENT;
  return guarded(instance->host(), [&] {
    const std::vector<FaceDetection>& faces = instance->detect(view(*image));
    for (std::size_t i = 0; i < faces.size() && i < capacity; ++i)
      boxes[i] = {faces[i].box.x0, faces[i].box.y0, faces[i].box.x1, faces[i].box.y1, faces[i].score};
    return faces.size() > capacity ? int(FACELAB_TRUNCATED) : int(faces.size());
  });
}

int predict(void* opaque, const facelab_image* image, const facelab_box* box, const float* previous, float* points,
            float* confidence, float* presence) {
  auto* instance = static_cast<Instance*>(opaque);
  if (!instance || !valid(image) || (!box && !previous) || !points || !confidence) return FACELAB_BAD_ARGUMENT;
  if (previous)
    for (int i = 0; i < FaceMesh::kPoints * 3; ++i)
      if (!std::isfinite(previous[i])) return FACELAB_BAD_ARGUMENT;
  return guarded(instance->host(), [&] {
    const Box face = box ? Box{box->x0, box->y0, box->x1, box->y1} : Box{};
    const FaceMesh mesh = instance->predict(view(*image), face, previous);
    std::copy(mesh.points.begin(), mesh.points.end(), points);
    // The model places every point or none: its one presence score is each point's confidence.
    std::fill(confidence, confidence + FaceMesh::kPoints, mesh.presence);
    if (presence) *presence = mesh.presence;
    return int(FACELAB_OK);
  });
}

const facelab_landmark_detector kDetector = {
    sizeof(facelab_landmark_detector),
    "mediapipe478",
    "1.0.0",
    "mediapipe478",
    FaceMesh::kPoints,
    3,
    "MediaPipe BlazeFace short-range detector and FaceLandmarker v2 (478 points with irises, relative depth) "
    "on OpenCV dnn; tracking crops from the previous frame's points",
    create,
    destroy,
    model_id,
    detect,
    predict,
    nullptr,
};

}  // namespace

extern "C" {

FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return FACELAB_PLUGIN_ABI_VERSION; }

FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host, facelab_registry* registry) {
  if (!host || !registry || host->struct_size < offsetof(facelab_host_api, register_landmark_detector) +
                                                    sizeof(host->register_landmark_detector))
    return FACELAB_BAD_ARGUMENT;
  return host->register_landmark_detector(registry, &kDetector);
}
}
