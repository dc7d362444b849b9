#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "facelab/plugin/landmarks.h"
#include "facelab/plugin_host.h"
#include "host_callbacks.h"

namespace fs = std::filesystem;

namespace facelab {
namespace {

// Detectors that report more faces than this are broken, not busy.
constexpr uint32_t kMaxFaces = 4096;

facelab_image to_c(const RgbImageView& image) {
  return {static_cast<uint32_t>(image.width), static_cast<uint32_t>(image.height),
          static_cast<uint32_t>(image.row_stride), image.rgb};
}

bool has_set_frame(const facelab_landmark_detector* d) {
  return d->struct_size >= offsetof(facelab_landmark_detector, set_frame) + sizeof(d->set_frame) &&
         d->set_frame != nullptr;
}

}  // namespace

LandmarkDetector::LandmarkDetector(const PluginHost& host, const std::string& name, const json::Value& config,
                                   const fs::path& config_dir)
    : info_(host.landmark_detector(name)) {
  const auto& registered = host.registered_.at(name);
  descriptor_ = registered.descriptor;
  json::Value resolved = config.is_null() ? json::Value::object() : config;
  if (resolved.is_object() && resolved.contains("path") && resolved["path"].is_string()) {
    const fs::path p = resolved["path"].get<std::string>();
    if (p.is_relative() && !config_dir.empty()) resolved["path"] = (config_dir / p).lexically_normal().string();
  }
  const std::string text = resolved.dump();
  host::clear_error();
  const int status = descriptor_->create(registered.api, text.c_str(), &instance_);
  if (status != FACELAB_OK || !instance_) {
    instance_ = nullptr;
    throw failure("create", status == FACELAB_OK ? FACELAB_ERROR : status);
  }
}

LandmarkDetector::~LandmarkDetector() {
  if (instance_) descriptor_->destroy(instance_);
}

LandmarkDetector::LandmarkDetector(LandmarkDetector&& other) noexcept
    : info_(std::move(other.info_)),
      descriptor_(std::exchange(other.descriptor_, nullptr)),
      instance_(std::exchange(other.instance_, nullptr)) {}

LandmarkDetector& LandmarkDetector::operator=(LandmarkDetector&& other) noexcept {
  if (this != &other) {
    if (instance_) descriptor_->destroy(instance_);
    info_ = std::move(other.info_);
    descriptor_ = std::exchange(other.descriptor_, nullptr);
    instance_ = std::exchange(other.instance_, nullptr);
  }
  return *this;
}

Error LandmarkDetector::failure(const char* call, int status) const {
  const std::string text = host::last_error();
  return Error(ErrorKind::kPlugin, "landmark plugin '" + info_.name + "': " + call + " failed (" +
                                       host::status_text(status) + ")" + (text.empty() ? "" : ": " + text));
}

std::string LandmarkDetector::model_id() const {
  host::clear_error();
  const char* id = descriptor_->model_id(instance_);
  if (!id) throw failure("model_id", FACELAB_ERROR);
  return id;
}

void LandmarkDetector::set_frame(int frame) {
  if (!has_set_frame(descriptor_)) return;
  host::clear_error();
  const int status = descriptor_->set_frame(instance_, frame);
  if (status != FACELAB_OK) throw failure("set_frame", status);
}

std::vector<FaceBox> LandmarkDetector::detect(const RgbImageView& image) {
  const facelab_image c = to_c(image);
  std::vector<facelab_box> boxes(16);
  for (;;) {
    host::clear_error();
    const int n = descriptor_->detect(instance_, &c, boxes.data(), static_cast<uint32_t>(boxes.size()));
    if (n == FACELAB_TRUNCATED && boxes.size() < kMaxFaces) {
      boxes.resize(boxes.size() * 4);
      continue;
    }
    if (n < 0) throw failure("detect", n);
    if (static_cast<std::size_t>(n) > boxes.size())
      throw Error(ErrorKind::kPlugin, "landmark plugin '" + info_.name + "': detect returned " +
                                          std::to_string(n) + " faces for an array of " +
                                          std::to_string(boxes.size()));
    std::vector<FaceBox> out;
    out.reserve(n);
    for (int i = 0; i < n; ++i) out.push_back({boxes[i].x0, boxes[i].y0, boxes[i].x1, boxes[i].y1, boxes[i].score});
    return out;
  }
}

std::vector<FaceBox> LandmarkDetector::detect(const RgbImageView& image, const FaceBox& region) {
  const auto clip = [](double v, int size) { return std::clamp(static_cast<int>(v), 0, size); };
  const int x0 = clip(std::floor(region.x0), image.width), x1 = clip(std::ceil(region.x1), image.width);
  const int y0 = clip(std::floor(region.y0), image.height), y1 = clip(std::ceil(region.y1), image.height);
  if (x1 <= x0 || y1 <= y0) return {};
  const RgbImageView part{x1 - x0, y1 - y0, image.row_stride,
                          image.rgb + static_cast<std::size_t>(y0) * image.row_stride + static_cast<std::size_t>(x0) * 3};
  std::vector<FaceBox> boxes = detect(part);
  for (FaceBox& b : boxes) b = {b.x0 + x0, b.y0 + y0, b.x1 + x0, b.y1 + y0, b.score};
  return boxes;
}

LandmarkPrediction LandmarkDetector::predict(const RgbImageView& image, const FaceBox& box,
                                             const std::vector<float>* previous) {
  const std::size_t values = static_cast<std::size_t>(info_.point_count) * info_.dimensions;
  if (previous && previous->size() != values)
    throw Error(ErrorKind::kUsage, "landmark plugin '" + info_.name + "': previous points hold " +
                                       std::to_string(previous->size()) + " values, the layout needs " +
                                       std::to_string(values));
  const facelab_image c = to_c(image);
  const facelab_box b{static_cast<float>(box.x0), static_cast<float>(box.y0), static_cast<float>(box.x1),
                      static_cast<float>(box.y1), static_cast<float>(box.score)};
  LandmarkPrediction out;
  out.points.assign(values, 0.0f);
  out.confidence.assign(info_.point_count, 0.0f);
  // A plugin that knows no presence leaves it untouched: NaN marks that.
  float presence = std::numeric_limits<float>::quiet_NaN();
  host::clear_error();
  const int status = descriptor_->predict(instance_, &c, &b, previous ? previous->data() : nullptr,
                                          out.points.data(), out.confidence.data(), &presence);
  if (status != FACELAB_OK) throw failure("predict", status);
  if (!std::isnan(presence)) out.presence = presence;
  return out;
}

}  // namespace facelab
