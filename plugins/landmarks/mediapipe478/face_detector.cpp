#include "face_detector.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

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

// The network's detection heads, as OpenCV names the layers of the converted TFLite graph: per stride, a box
// regressor (16 values per anchor) and a classifier (one logit per anchor), with the anchors of a cell in
// the channels. Asking for them instead of the reshaped outputs lets the network run at any input size.
struct Head {
  const char* regressor;
  const char* classifier;
  int stride;
};
constexpr Head kHeads[] = {{"regressor_8", "classificator_8", 8}, {"regressor_16", "classificator_16", 16}};

// The layer whose name ends with `suffix` (OpenCV 4.6 prefixes ONNX node names with "onnx_node!").
std::string layer_named(const cv::dnn::Net& net, const std::string& path, const std::string& suffix) {
  for (const std::string& name : net.getLayerNames())
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        (name.size() == suffix.size() || name[name.size() - suffix.size() - 1] == '!'))
      return name;
  throw ModelError(path + ": the model has no layer '" + suffix + "' (not BlazeFace short-range?)");
}

// Networks kept per input shape: OpenCV reallocates a network whenever its input shape changes.
constexpr std::size_t kMaxShapes = 16;

}  // namespace

std::vector<double> pyramid_scales(int width, int height, float min_face) {
  const double letterbox = double(FaceDetector::kInputSize) / std::max(width, height);
  std::vector<double> scales;
  // A level less than 1.5× the letterbox's size finds nothing the letterbox does not.
  for (double s = std::min(FaceDetector::kMaxUpsample, FaceDetector::kSmallestInputFace / double(min_face));
       s > 1.5 * letterbox; s /= 2)
    scales.push_back(s);
  scales.push_back(letterbox);
  return scales;
}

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
  ModelFile file;
  cv::dnn::Net net;
  std::vector<Point2> anchors = ssd_anchors();
  std::vector<std::pair<std::string, std::string>> heads;  // layer names of kHeads
  std::map<std::pair<int, int>, cv::dnn::Net> nets_by_shape;

  // Candidates in continuous pixels of `input` (8-bit RGB, sides multiples of 16), from the heads.
  std::vector<FaceDetection> run_heads(const cv::Mat& input, float min_score);
};

FaceDetector::FaceDetector(const ModelFile& model)
    : model_(new Model{model, load_network(model, {"regressors", "classificators"})}) {
  for (const Head& head : kHeads)
    model_->heads.emplace_back(layer_named(model_->net, model.path, head.regressor),
                               layer_named(model_->net, model.path, head.classifier));
}
FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<FaceDetection> FaceDetector::detect(const ImageView& image, float min_score) {
  return detect(image, Box{0, 0, float(image.width), float(image.height)}, min_score);
}

std::vector<FaceDetection> FaceDetector::detect(const ImageView& image, const Box& region, float min_score) {
  return weighted_nms(letterbox_candidates(image, region, min_score, 0), kNmsIou);
}

std::vector<FaceDetection> FaceDetector::letterbox_candidates(const ImageView& image, const Box& region,
                                                              float min_score, float min_input_width) {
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
    throw ModelError(model_->file.path + ": unexpected output sizes (not BlazeFace short-range?)");

  std::vector<FaceDetection> faces;
  for (FaceDetection& face :
       decode_detections(outputs[0].ptr<float>(), outputs[1].ptr<float>(), model_->anchors, min_score)) {
    if (face.box.width() * kInputSize < min_input_width) continue;
    const Point2 p0 = letterbox.to_image(face.box.x0, face.box.y0);
    const Point2 p1 = letterbox.to_image(face.box.x1, face.box.y1);
    face.box = {p0.x, p0.y, p1.x, p1.y};
    for (Point2& k : face.keypoints) k = letterbox.to_image(k.x, k.y);
    faces.push_back(face);
  }
  return faces;
}

std::vector<FaceDetection> FaceDetector::Model::run_heads(const cv::Mat& input, float min_score) {
  const std::pair<int, int> shape(input.cols, input.rows);
  auto found = nets_by_shape.find(shape);
  if (found == nets_by_shape.end()) {
    if (nets_by_shape.size() >= kMaxShapes) nets_by_shape.clear();
    found = nets_by_shape.emplace(shape, load_network(file, {})).first;
  }
  cv::dnn::Net& level_net = found->second;
  level_net.setInput(cv::dnn::blobFromImage(input, 1.0 / 127.5, input.size(), cv::Scalar::all(127.5), false));
  std::vector<cv::String> names;
  for (const auto& [regressor, classifier] : heads) names.push_back(regressor), names.push_back(classifier);
  std::vector<cv::Mat> outputs;
  level_net.forward(outputs, names);

  std::vector<FaceDetection> candidates;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    const cv::Mat& regressor = outputs[2 * h];
    const cv::Mat& logits = outputs[2 * h + 1];
    const int anchors = logits.size[1], rows = logits.size[2], cols = logits.size[3];
    const float stride = float(kHeads[h].stride);
    if (regressor.size[1] != anchors * kRegressorWidth || regressor.size[2] != rows || regressor.size[3] != cols)
      throw ModelError(file.path + ": unexpected head sizes (not BlazeFace short-range?)");
    const float* r = regressor.ptr<float>();
    const float* l = logits.ptr<float>();
    const std::size_t plane = std::size_t(rows) * cols;
    for (int a = 0; a < anchors; ++a)
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) {
          const std::size_t cell = std::size_t(y) * cols + x;
          const float score = sigmoid(l[a * plane + cell]);
          if (score < min_score) continue;
          const auto value = [&](int k) { return r[(std::size_t(a) * kRegressorWidth + k) * plane + cell]; };
          const float ax = (x + 0.5f) * stride, ay = (y + 0.5f) * stride;
          const float cx = value(0) + ax, cy = value(1) + ay, w = value(2), h_ = value(3);
          FaceDetection d;
          d.box = {cx - w / 2, cy - h_ / 2, cx + w / 2, cy + h_ / 2};
          d.score = score;
          for (int k = 0; k < 6; ++k) d.keypoints[k] = {value(4 + 2 * k) + ax, value(5 + 2 * k) + ay};
          candidates.push_back(d);
        }
  }
  return candidates;
}

std::vector<FaceDetection> FaceDetector::detect_at_every_scale(const ImageView& image, const ScaleSearch& search,
                                                               float min_score) {
  const cv::Mat frame(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb), image.row_stride);
  const std::vector<double> scales = pyramid_scales(image.width, image.height, search.min_face);
  // Each level keeps the faces of its band, kSmallestInputFace to kLargestLevelFace wide (the finest level
  // everything under that too, the letterbox everything over): below the band a level's boxes are loose (up
  // to 30 % off) and the finer level has the face; above it the next level has it, and a face larger than
  // every band is left to the letterbox alone, which finds it as detect() does. The letterbox (the last
  // level) runs as detect() runs it; suppression waits until all levels are in.
  const float coarse_min_width = scales.size() > 1 ? kSmallestInputFace : 0;
  std::vector<FaceDetection> candidates = letterbox_candidates(
      image, Box{0, 0, float(image.width), float(image.height)}, min_score, coarse_min_width);
  const auto round16 = [](int n) { return (n + 15) / 16 * 16; };
  const int tile = std::max(kInputSize, round16(search.tile_size));
  const int overlap = std::clamp(search.tile_overlap, 0, tile / 2);
  for (std::size_t level = 0; level + 1 < scales.size(); ++level) {
    // The level in full (pixel centres aligned: continuous coordinates scale by the size ratio), from the
    // plate itself: area averaging to shrink, bilinear to enlarge.
    const cv::Size size(std::max(1, int(std::lround(image.width * scales[level]))),
                        std::max(1, int(std::lround(image.height * scales[level]))));
    cv::Mat resampled;
    cv::resize(frame, resampled, size, 0, 0, scales[level] < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    const float to_image_x = float(image.width) / size.width, to_image_y = float(image.height) / size.height;
    // Tiles of at most `tile` px, overlapping by `overlap`, spread evenly over the level.
    const auto starts = [&](int length) {
      std::vector<int> origin{0};
      if (length <= tile) return origin;
      const int count = 1 + (length - tile + (tile - overlap) - 1) / (tile - overlap);
      for (int i = 1; i < count; ++i) origin.push_back(int(std::lround(double(length - tile) * i / (count - 1))));
      return origin;
    };
    for (const int y0 : starts(size.height))
      for (const int x0 : starts(size.width)) {
        const cv::Rect part(x0, y0, std::min(tile, size.width - x0), std::min(tile, size.height - y0));
        // Zero padding to the network's multiple of 16, as MediaPipe pads its letterbox.
        cv::Mat input(round16(part.height), round16(part.width), CV_8UC3, cv::Scalar::all(0));
        resampled(part).copyTo(input(cv::Rect(0, 0, part.width, part.height)));
        for (FaceDetection& d : model_->run_heads(input, min_score)) {
          const auto to_image = [&](Point2 p) { return Point2{(p.x + x0) * to_image_x, (p.y + y0) * to_image_y}; };
          const Point2 p0 = to_image({d.box.x0, d.box.y0}), p1 = to_image({d.box.x1, d.box.y1});
          if ((level > 0 && d.box.width() < kSmallestInputFace) || d.box.width() >= kLargestLevelFace) continue;
          d.box = {p0.x, p0.y, p1.x, p1.y};
          for (Point2& k : d.keypoints) k = to_image(k);
          candidates.push_back(d);
        }
      }
  }
  return weighted_nms(std::move(candidates), kNmsIou);
}

}  // namespace facelab::mediapipe478
