// BlazeFace short-range face detection (MediaPipe; shared/models/mediapipe/README.md §1) on OpenCV's dnn:
// a letterboxed 128×128 input, 896 SSD anchors, sigmoid scores and weighted non-maximum suppression; and the
// same network over an image pyramid in large tiles, for faces of every size. Plain C++ under the plugin's C
// ABI layer (plugin.cpp); OpenCV stays inside the .cpp files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace facelab::mediapipe478 {

struct ModelFile;

// An interleaved 8-bit RGB image, top row first, owned by the caller.
struct ImageView {
  int width = 0, height = 0;
  std::size_t row_stride = 0;  // bytes from one row to the next
  const std::uint8_t* rgb = nullptr;
};

struct Point2 {
  float x = 0, y = 0;
};

// [x0, y0, x1, y1] in continuous pixel coordinates: pixel (i, j)'s centre is (i + 0.5, j + 0.5).
struct Box {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
  Point2 centre() const { return {(x0 + x1) / 2, (y0 + y1) / 2}; }
};

float intersection_over_union(const Box& a, const Box& b);

// A model file that cannot be read or loaded, or a model whose outputs are not the expected ones. The
// message names the file. (Plugins depend on the ABI headers only, so this is not facelab::Error; the C
// layer turns it into FACELAB_ERROR with this text.)
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// BlazeFace's keypoints, named for the subject's sides: the right eye is on the image left of a frontal,
// unmirrored photo.
enum FaceKeypoint { kRightEye = 0, kLeftEye, kNoseTip, kMouthCentre, kRightEarTragion, kLeftEarTragion };

struct FaceDetection {
  Box box;
  float score = 0;  // sigmoid of the classifier logit, in [0, 1]
  std::array<Point2, 6> keypoints;
};

// The 896 anchor centres, normalised to the 128×128 input, in the model's output order: 16×16 cells with 2
// anchors each (stride 8), then 8×8 cells with 6 each (stride 16); y, then x, then anchor.
std::vector<Point2> ssd_anchors();

// The candidates scoring at least `min_score` among the raw outputs (`regressors` 896×16 in input pixels,
// `logits` 896), in coordinates normalised to the input.
std::vector<FaceDetection> decode_detections(const float* regressors, const float* logits,
                                             const std::vector<Point2>& anchors, float min_score);

// MediaPipe's WEIGHTED suppression: the best remaining candidate and every one overlapping it by more than
// `iou_threshold` form a cluster whose box and keypoints are their score-weighted mean and whose score is
// the best one's. Returns the clusters, best first. Averaging (not discarding) the overlapping candidates is
// what steadies the box from frame to frame.
std::vector<FaceDetection> weighted_nms(std::vector<FaceDetection> candidates, float iou_threshold);

// Where the detector looks for faces of every size (FaceDetector::detect_at_every_scale).
struct ScaleSearch {
  float min_face = 36;     // the smallest face width to find, image pixels
  int tile_size = 1024;    // a pyramid level larger than this (network input pixels) is run in tiles
  int tile_overlap = 128;  // input pixels shared by neighbouring tiles: more than the largest face a level finds
};

// The resampling factor of each pyramid level, finest first: the finest puts a `min_face` face at
// kSmallestInputFace pixels (at most kMaxUpsample× the image), each next one halves it, down to the level
// whose long side is the input's 128 pixels (the whole-frame letterbox), which is always searched.
std::vector<double> pyramid_scales(int width, int height, float min_face);

class FaceDetector {
 public:
  static constexpr int kInputSize = 128;
  static constexpr float kNmsIou = 0.3f;
  // The network's range, measured on the shared photographs pasted over texture into its input: every face
  // from 16 px wide is found (scores 0.76 at 16, above 0.86 from 18, boxes within 7 % from 18), none under
  // 12. Each level halves the last and takes its faces from 18 to 48 px wide: every face lies in one
  // level's band, and those of 36–48 px in two.
  static constexpr float kSmallestInputFace = 18;
  static constexpr float kLargestLevelFace = 48;
  static constexpr double kMaxUpsample = 2;

  // Throws ModelError naming the file when OpenCV cannot load it.
  explicit FaceDetector(const ModelFile& model);
  ~FaceDetector();
  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;

  // Faces in the whole image, best first, in its continuous pixel coordinates.
  std::vector<FaceDetection> detect(const ImageView& image, float min_score);
  // Faces in `region` of the image (letterboxed on its own; parts outside the image read as black).
  std::vector<FaceDetection> detect(const ImageView& image, const Box& region, float min_score);
  // Faces of every width from `search.min_face` up: each level of pyramid_scales() but the letterbox goes
  // through the network at its own size (the network is convolutional: a level, or a tile of it, is one
  // input whose anchors lie on its own 8 and 16 px grids), and the candidates of all levels go through one
  // weighted suppression. Large tiles cost the network less than overlapping 128×128 windows over the same
  // area (measured 2.7× less at 0.5× of 1920×1080).
  std::vector<FaceDetection> detect_at_every_scale(const ImageView& image, const ScaleSearch& search, float min_score);

 private:
  // The candidates of `region` letterboxed into the 128 input, before suppression, in image coordinates;
  // those narrower than `min_input_width` input pixels left out.
  std::vector<FaceDetection> letterbox_candidates(const ImageView& image, const Box& region, float min_score,
                                                  float min_input_width);

  struct Model;
  std::unique_ptr<Model> model_;
};

}  // namespace facelab::mediapipe478
