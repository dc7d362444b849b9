#include "face_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "dnn_network.h"

namespace facelab::mediapipe478 {
namespace {

constexpr int kAnchors = 896;
constexpr int kRegressorWidth = 16;  // box centre (2), size (2), 6 keypoints (12)

float sigmoid(float logit) { return 1.0f / (1.0f + std::exp(-std::clamp(logit, -100.0f, 100.0f))); }

// The letterbox placing an integer pixel rectangle of the image, aspect kept, centred in the input.
struct Letterbox {
  cv::Rect rect;       // in image pixels
  cv::Rect placement;  // where it lands in the 128×128 input

  // A point normalised to the input back to continuous image coordinates.
  Point2 to_image(float u, float v) const {
    const float s = FaceDetector::kInputSize;
    return {rect.x + (u * s - placement.x) * rect.width / placement.width,
            rect.y + (v * s - placement.y) * rect.height / placement.height};
  }
};

Letterbox fit(const cv::Rect& rect) {
  const double scale = double(FaceDetector::kInputSize) / std::max(rect.width, rect.height);
  const int w = std::max(1, int(std::lround(rect.width * scale)));
  const int h = std::max(1, int(std::lround(rect.height * scale)));
  return {rect, cv::Rect((FaceDetector::kInputSize - w) / 2, (FaceDetector::kInputSize - h) / 2, w, h)};
}

}  // namespace

float intersection_over_union(const Box& a, const Box& b) {
  const float w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const float h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (w <= 0 || h <= 0) return 0;
  const float overlap = w * h;
  return overlap / (a.width() * a.height() + b.width() * b.height() - overlap);
}

std::vector<Point2> ssd_anchors() {
  std::vector<Point2> anchors;
  anchors.reserve(kAnchors);
  for (const auto& [cells, per_cell] : {std::pair{16, 2}, std::pair{8, 6}})
    for (int y = 0; y < cells; ++y)
      for (int x = 0; x < cells; ++x)
        for (int k = 0; k < per_cell; ++k) anchors.push_back({(x + 0.5f) / cells, (y + 0.5f) / cells});
  return anchors;
}

std::vector<FaceDetection> decode_detections(const float* regressors, const float* logits,
                                             const std::vector<Point2>& anchors, float min_score) {
  std::vector<FaceDetection> candidates;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const float score = sigmoid(logits[i]);
    if (score < min_score) continue;
    const float* r = regressors + i * kRegressorWidth;
    const float s = FaceDetector::kInputSize;
    const Point2 centre{r[0] / s + anchors[i].x, r[1] / s + anchors[i].y};
    const float w = r[2] / s, h = r[3] / s;
    FaceDetection d;
    d.box = {centre.x - w / 2, centre.y - h / 2, centre.x + w / 2, centre.y + h / 2};
    d.score = score;
    for (int k = 0; k < 6; ++k) d.keypoints[k] = {r[4 + 2 * k] / s + anchors[i].x, r[5 + 2 * k] / s + anchors[i].y};
    candidates.push_back(d);
  }
  return candidates;
}

std::vector<FaceDetection> weighted_nms(std::vector<FaceDetection> candidates, float iou_threshold) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const FaceDetection& a, const FaceDetection& b) { return a.score > b.score; });
  std::vector<FaceDetection> clusters;
  std::vector<bool> taken(candidates.size(), false);
  for (std::size_t best = 0; best < candidates.size(); ++best) {
    if (taken[best]) continue;
    FaceDetection mean;
    mean.score = candidates[best].score;
    double weight = 0;
    std::array<double, 16> sum{};
    for (std::size_t j = best; j < candidates.size(); ++j) {
      if (taken[j]) continue;
      if (j != best && intersection_over_union(candidates[best].box, candidates[j].box) <= iou_threshold) continue;
      taken[j] = true;
      const FaceDetection& c = candidates[j];
      const float coordinates[4] = {c.box.x0, c.box.y0, c.box.x1, c.box.y1};
      for (int k = 0; k < 4; ++k) sum[k] += double(c.score) * coordinates[k];
      for (int k = 0; k < 6; ++k) {
        sum[4 + 2 * k] += double(c.score) * c.keypoints[k].x;
        sum[5 + 2 * k] += double(c.score) * c.keypoints[k].y;
      }
      weight += c.score;
    }
    mean.box = {float(sum[0] / weight), float(sum[1] / weight), float(sum[2] / weight), float(sum[3] / weight)};
    for (int k = 0; k < 6; ++k) mean.keypoints[k] = {float(sum[4 + 2 * k] / weight), float(sum[5 + 2 * k] / weight)};
    clusters.push_back(mean);
  }
  return clusters;
}

struct FaceDetector::Model {
  std::string path;
  cv::dnn::Net net;
  std::vector<Point2> anchors = ssd_anchors();
};

FaceDetector::FaceDetector(const ModelFile& model)
    : model_(new Model{model.path, load_network(model, {"regressors", "classificators"})}) {}
FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<FaceDetection> FaceDetector::detect(const ImageView& image, float min_score) {
  return detect(image, Box{0, 0, float(image.width), float(image.height)}, min_score);
}

std::vector<FaceDetection> FaceDetector::detect(const ImageView& image, const Box& region, float min_score) {
  const cv::Mat frame(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb), image.row_stride);
  const cv::Point corner(int(std::floor(region.x0)), int(std::floor(region.y0)));
  const cv::Rect rect(corner, cv::Point(int(std::ceil(region.x1)), int(std::ceil(region.y1))));
  const cv::Rect inside = rect & cv::Rect(0, 0, image.width, image.height);
  if (inside.empty()) return {};

  cv::Mat source = frame(inside);
  if (inside != rect)
    cv::copyMakeBorder(source, source, inside.y - rect.y, rect.br().y - inside.br().y, inside.x - rect.x,
                       rect.br().x - inside.br().x, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const Letterbox letterbox = fit(rect);
  cv::Mat input(kInputSize, kInputSize, CV_8UC3, cv::Scalar::all(0));
  // INTER_AREA, as MediaPipe: large frames shrink by 10× or more, where bilinear sampling would alias.
  cv::resize(source, input(letterbox.placement), letterbox.placement.size(), 0, 0, cv::INTER_AREA);

  // The image is RGB already, so no channel swap; the model wants values in [-1, 1].
  model_->net.setInput(cv::dnn::blobFromImage(input, 1.0 / 127.5, input.size(), cv::Scalar::all(127.5), false));
  std::vector<cv::Mat> outputs;
  model_->net.forward(outputs, std::vector<cv::String>{"regressors", "classificators"});
  if (outputs[0].total() != std::size_t(kAnchors) * kRegressorWidth || outputs[1].total() != std::size_t(kAnchors))
    throw ModelError(model_->path + ": unexpected output sizes (not BlazeFace short-range?)");

  std::vector<FaceDetection> faces = weighted_nms(
      decode_detections(outputs[0].ptr<float>(), outputs[1].ptr<float>(), model_->anchors, min_score), kNmsIou);
  for (FaceDetection& face : faces) {
    const Point2 p0 = letterbox.to_image(face.box.x0, face.box.y0);
    const Point2 p1 = letterbox.to_image(face.box.x1, face.box.y1);
    face.box = {p0.x, p0.y, p1.x, p1.y};
    for (Point2& k : face.keypoints) k = letterbox.to_image(k.x, k.y);
  }
  return faces;
}

}  // namespace facelab::mediapipe478
