// dlib68: dlib's HOG frontal face detector and its 68-point (iBUG) shape predictor behind FaceLab's
// landmark plugin ABI. All of dlib lives in this one file: its headers cost most of the build.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "facelab/plugin/landmarks.h"
#include "sha256.h"

namespace {

constexpr const char* kDefaultModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
constexpr int kPoints = 68;
// Images are enlarged (by an integer factor) until their long side reaches this: the HOG detector's window
// is 80 px and a 176×144 plate holds faces of about 60. Not further: on the 512 px astronaut test image a
// 2× enlargement made the mission patch a second "face", and every factor of 2 costs 4× the time.
constexpr int kDetectionLongSide = 512;

// How the detector's box relates to the bounds of the inner points (17-67: brows, nose, eyes, mouth), so that
// tracking mode can turn the previous frame's points into the kind of box the predictor was trained on. The
// jaw (0-16) is left out: a box sized on it grows with every frame the jaw points drift outward. Measured on
// the three test photographs and eight synthetic plates: the box is square, 1.19-1.48 (mean 1.38) times the
// mean of the inner points' width and height, centred on them in x, its centre 0.06 of their height below.
constexpr int kFirstInnerPoint = 17;
constexpr double kBoxSideOverInnerSize = 1.38;
constexpr double kBoxCentreBelowInnerCentre = 0.06;

struct Instance {
  const facelab_host_api* host = nullptr;
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  std::string model_path;
  std::string model_sha256;  // computed on first use: reading 100 MB costs more than a plate
  int upsample = 0;          // 0: automatic
};

int fail(const facelab_host_api* host, const std::string& message, int status = FACELAB_ERROR) {
  if (host) host->set_error(host->host, message.c_str());
  return status;
}

void warn(const facelab_host_api* host, const std::string& message) {
  host->log(host->host, FACELAB_LOG_WARNING, message.c_str());
}

int upsample_factor(const Instance& self, const facelab_image& image) {
  if (self.upsample > 0) return self.upsample;
  const int long_side = static_cast<int>(std::max(image.width, image.height));
  return std::max(1, (kDetectionLongSide + long_side - 1) / long_side);
}

// Bilinear enlargement by an integer factor with pixel centres aligned (DESIGN.md §4): enlarged pixel
// X samples the source at (X + 0.5) / s − 0.5, so continuous positions simply scale by s.
dlib::array2d<dlib::rgb_pixel> enlarged(const facelab_image& image, int s) {
  dlib::array2d<dlib::rgb_pixel> out(static_cast<long>(image.height) * s, static_cast<long>(image.width) * s);
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  for (long y = 0; y < out.nr(); ++y) {
    const double sy = std::clamp((y + 0.5) / s - 0.5, 0.0, h - 1.0);
    const int y0 = std::min(static_cast<int>(sy), h - 2 < 0 ? 0 : h - 2);
    const int y1 = std::min(y0 + 1, h - 1);
    const double fy = sy - y0;
    const uint8_t* r0 = image.rgb + static_cast<std::size_t>(y0) * image.row_stride;
    const uint8_t* r1 = image.rgb + static_cast<std::size_t>(y1) * image.row_stride;
    for (long x = 0; x < out.nc(); ++x) {
      const double sx = std::clamp((x + 0.5) / s - 0.5, 0.0, w - 1.0);
      const int x0 = std::min(static_cast<int>(sx), w - 2 < 0 ? 0 : w - 2);
      const int x1 = std::min(x0 + 1, w - 1);
      const double fx = sx - x0;
      unsigned char c[3];
      for (int k = 0; k < 3; ++k) {
        const double top = r0[x0 * 3 + k] * (1 - fx) + r0[x1 * 3 + k] * fx;
        const double bottom = r1[x0 * 3 + k] * (1 - fx) + r1[x1 * 3 + k] * fx;
        c[k] = static_cast<unsigned char>(std::lround(top * (1 - fy) + bottom * fy));
      }
      out[y][x] = dlib::rgb_pixel(c[0], c[1], c[2]);
    }
  }
  return out;
}

bool valid(const facelab_image* image) {
  return image && image->rgb && image->width > 0 && image->height > 0 && image->row_stride >= 3 * image->width;
}

int create(const facelab_host_api* host, const char* config_json, void** instance) {
  if (!host || !instance) return FACELAB_BAD_ARGUMENT;
  try {
    const auto config = nlohmann::json::parse(config_json ? config_json : "{}");
    if (!config.is_object()) return fail(host, "the config is not a JSON object", FACELAB_BAD_ARGUMENT);
    auto self = std::make_unique<Instance>();
    self->host = host;
    for (const auto& [key, value] : config.items()) {
      if (key == "model") {
        if (!value.is_string()) return fail(host, "config key 'model': expected a path", FACELAB_BAD_ARGUMENT);
      } else if (key == "upsample") {
        if (!value.is_number_integer() || value.get<int>() < 1 || value.get<int>() > 16)
          return fail(host, "config key 'upsample': expected an integer factor in [1, 16]", FACELAB_BAD_ARGUMENT);
        self->upsample = value.get<int>();
      } else if (key != "plugin") {
        warn(host, "unknown config key '" + key + "' ignored");
      }
    }
    self->model_path = config.value("model", std::string(kDefaultModel));
    if (!self->model_path.empty() && self->model_path.front() != '/') {
      std::vector<char> path(4096);
      const int n = host->find_data_file(host->host, self->model_path.c_str(), path.data(),
                                         static_cast<uint32_t>(path.size()));
      if (n < 0) return fail(host, "model " + self->model_path + " is not among FaceLab's data files");
      self->model_path.assign(path.data(), static_cast<std::size_t>(n));
    }
    try {
      dlib::deserialize(self->model_path) >> self->predictor;
    } catch (const std::exception& e) {
      return fail(host, "cannot read the shape predictor " + self->model_path + ": " + e.what());
    }
    if (self->predictor.num_parts() != kPoints)
      return fail(host, self->model_path + " predicts " + std::to_string(self->predictor.num_parts()) +
                            " points, not the 68 of ibug68");
    *instance = self.release();
    return FACELAB_OK;
  } catch (const std::exception& e) {
    return fail(host, std::string("config: ") + e.what(), FACELAB_BAD_ARGUMENT);
  }
}

void destroy(void* instance) { delete static_cast<Instance*>(instance); }

const char* model_id(void* instance) {
  auto* self = static_cast<Instance*>(instance);
  if (self->model_sha256.empty()) self->model_sha256 = facelab::plugin_support::sha256_file(self->model_path);
  if (self->model_sha256.empty()) {
    fail(self->host, "cannot read " + self->model_path + " to hash it");
    return nullptr;
  }
  return self->model_sha256.c_str();
}

int detect(void* instance, const facelab_image* image, facelab_box* boxes, uint32_t capacity) {
  auto* self = static_cast<Instance*>(instance);
  if (!valid(image) || (!boxes && capacity > 0)) return fail(self->host, "bad image or box array", FACELAB_BAD_ARGUMENT);
  try {
    const int s = upsample_factor(*self, *image);
    const auto img = enlarged(*image, s);
    std::vector<dlib::rect_detection> found;
    self->detector(img, found);
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
      return a.detection_confidence > b.detection_confidence;
    });
    const uint32_t n = std::min<uint32_t>(capacity, static_cast<uint32_t>(found.size()));
    for (uint32_t i = 0; i < n; ++i) {
      const auto& r = found[i].rect;
      // dlib's rectangle is inclusive pixel indices: [l, r + 1) × [t, b + 1) in continuous coordinates.
      // The SVM score (0 at the threshold, a few units for clear faces) goes through a logistic into [0, 1].
      boxes[i] = {static_cast<float>(r.left()) / s, static_cast<float>(r.top()) / s,
                  static_cast<float>(r.right() + 1) / s, static_cast<float>(r.bottom() + 1) / s,
                  static_cast<float>(1.0 / (1.0 + std::exp(-found[i].detection_confidence)))};
    }
    return found.size() > capacity ? FACELAB_TRUNCATED : static_cast<int>(n);
  } catch (const std::exception& e) {
    return fail(self->host, std::string("detection failed: ") + e.what());
  }
}

// The box the predictor expects for a face whose previous points are `previous` (continuous coordinates).
std::array<double, 4> box_from_points(const float* previous) {
  double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
  for (int i = kFirstInnerPoint; i < kPoints; ++i) {
    x0 = std::min<double>(x0, previous[2 * i]);
    x1 = std::max<double>(x1, previous[2 * i]);
    y0 = std::min<double>(y0, previous[2 * i + 1]);
    y1 = std::max<double>(y1, previous[2 * i + 1]);
  }
  const double side = kBoxSideOverInnerSize * 0.5 * ((x1 - x0) + (y1 - y0));
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1) + kBoxCentreBelowInnerCentre * (y1 - y0);
  return {cx - 0.5 * side, cy - 0.5 * side, cx + 0.5 * side, cy + 0.5 * side};
}

int predict(void* instance, const facelab_image* image, const facelab_box* box, const float* previous,
            float* points, float* confidence, float* presence) {
  auto* self = static_cast<Instance*>(instance);
  if (!valid(image) || !box || !points || !confidence)
    return fail(self->host, "bad image, box or output array", FACELAB_BAD_ARGUMENT);
  try {
    if (previous && !std::all_of(previous, previous + 2 * kPoints, [](float v) { return std::isfinite(v); }))
      previous = nullptr;
    const std::array<double, 4> b =
        previous ? box_from_points(previous) : std::array<double, 4>{box->x0, box->y0, box->x1, box->y1};
    if (!(b[2] > b[0]) || !(b[3] > b[1])) return fail(self->host, "an empty box", FACELAB_BAD_ARGUMENT);
    const int s = upsample_factor(*self, *image);
    // Only the box and a margin are enlarged: the regression trees sample close to the box, and enlarging
    // a whole 1080p frame costs a hundred times the prediction itself.
    const double margin = 0.5 * std::max(b[2] - b[0], b[3] - b[1]);
    const int x0 = std::clamp(static_cast<int>(std::floor(b[0] - margin)), 0, static_cast<int>(image->width) - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(b[1] - margin)), 0, static_cast<int>(image->height) - 1);
    const int x1 = std::clamp(static_cast<int>(std::ceil(b[2] + margin)), x0 + 1, static_cast<int>(image->width));
    const int y1 = std::clamp(static_cast<int>(std::ceil(b[3] + margin)), y0 + 1, static_cast<int>(image->height));
    facelab_image crop = *image;
    crop.rgb = image->rgb + static_cast<std::size_t>(y0) * image->row_stride + static_cast<std::size_t>(x0) * 3;
    crop.width = static_cast<uint32_t>(x1 - x0);
    crop.height = static_cast<uint32_t>(y1 - y0);
    const auto img = enlarged(crop, s);
    const dlib::rectangle rect(std::lround((b[0] - x0) * s), std::lround((b[1] - y0) * s),
                               std::lround((b[2] - x0) * s) - 1, std::lround((b[3] - y0) * s) - 1);
    const dlib::full_object_detection shape = self->predictor(img, rect);
    for (int i = 0; i < kPoints; ++i) {
      const dlib::point p = shape.part(i);
      points[2 * i] = static_cast<float>((p.x() + 0.5) / s + x0);
      points[2 * i + 1] = static_cast<float>((p.y() + 0.5) / s + y0);
      // The regression trees give no per-point confidence: every point is as good as the face.
      confidence[i] = 1.0f;
    }
    // Only a detector box carries evidence that a face is there; a box derived from last frame does not.
    if (presence && !previous) *presence = box->score;
    return FACELAB_OK;
  } catch (const std::exception& e) {
    return fail(self->host, std::string("prediction failed: ") + e.what());
  }
}

const facelab_landmark_detector kDetector = {
    sizeof(facelab_landmark_detector),
    "dlib68",
    "1.0.0",
    "ibug68",
    kPoints,
    2,
    "dlib HOG frontal face detector + 68-point shape predictor (iBUG 300-W)",
    create,
    destroy,
    model_id,
    detect,
    predict,
    nullptr,
};

}  // namespace

extern "C" FACELAB_PLUGIN_EXPORT uint32_t facelab_plugin_abi_version(void) { return FACELAB_PLUGIN_ABI_VERSION; }

extern "C" FACELAB_PLUGIN_EXPORT int facelab_plugin_register(const facelab_host_api* host,
                                                             facelab_registry* registry) {
  return host->register_landmark_detector(registry, &kDetector);
}
