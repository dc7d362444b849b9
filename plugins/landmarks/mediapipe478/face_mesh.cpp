#include "face_mesh.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "dnn_network.h"

namespace facelab::mediapipe478 {
namespace {

// MediaPipe's RectTransformation for both the detection and the landmark ROI: a square of 1.5 × the
// longer side, so that the whole head with some margin is in the crop.
constexpr float kRoiScale = 1.5f;

float rotation_between(const Point2& from, const Point2& to) { return std::atan2(to.y - from.y, to.x - from.x); }

}  // namespace

FaceRoi roi_from_detection(const FaceDetection& detection) {
  FaceRoi roi = roi_from_box(detection.box);
  roi.rotation = rotation_between(detection.keypoints[kRightEye], detection.keypoints[kLeftEye]);
  return roi;
}

FaceRoi roi_from_landmarks(const float* points) {
  Box bounds{points[0], points[1], points[0], points[1]};
  for (int i = 1; i < FaceMesh::kPoints; ++i) {
    const float x = points[3 * i], y = points[3 * i + 1];
    bounds = {std::min(bounds.x0, x), std::min(bounds.y0, y), std::max(bounds.x1, x), std::max(bounds.y1, y)};
  }
  FaceRoi roi = roi_from_box(bounds);
  const float* right = points + 3 * kRightEyeOuterCorner;
  const float* left = points + 3 * kLeftEyeOuterCorner;
  roi.rotation = rotation_between({right[0], right[1]}, {left[0], left[1]});
  return roi;
}

FaceRoi roi_from_box(const Box& box) { return {box.centre(), kRoiScale * std::max(box.width(), box.height()), 0}; }

std::array<double, 6> crop_to_image(const FaceRoi& roi, int n) {
  const double s = double(roi.side) / n;
  const double c = std::cos(double(roi.rotation)) * s, t = std::sin(double(roi.rotation)) * s;
  const double half = n / 2.0;
  return {c, -t, roi.centre.x - (c * half - t * half), t, c, roi.centre.y - (t * half + c * half)};
}

struct FaceMesh478::Model {
  std::string path;
  cv::dnn::Net net;
};

FaceMesh478::FaceMesh478(const ModelFile& model)
    : model_(new Model{model.path, load_network(model, {"Identity", "Identity_1"})}) {}
FaceMesh478::~FaceMesh478() = default;
FaceMesh478::FaceMesh478(FaceMesh478&&) noexcept = default;
FaceMesh478& FaceMesh478::operator=(FaceMesh478&&) noexcept = default;

FaceMesh FaceMesh478::predict(const ImageView& image, const FaceRoi& roi) {
  const std::array<double, 6> m = crop_to_image(roi, kInputSize);
  // warpAffine maps integer pixel indices, whose centres sit at +0.5 in continuous coordinates:
  // index_image = M·(index_crop + ½) − ½, which moves only the translation.
  const cv::Matx23d to_image_index(m[0], m[1], m[2] + 0.5 * (m[0] + m[1]) - 0.5,  //
                                   m[3], m[4], m[5] + 0.5 * (m[3] + m[4]) - 0.5);
  const cv::Mat frame(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb), image.row_stride);
  cv::Mat crop;
  cv::warpAffine(frame, crop, to_image_index, cv::Size(kInputSize, kInputSize), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));

  model_->net.setInput(cv::dnn::blobFromImage(crop, 1.0 / 255.0, crop.size(), cv::Scalar(), false));
  std::vector<cv::Mat> outputs;
  model_->net.forward(outputs, std::vector<cv::String>{"Identity", "Identity_1"});
  if (outputs[0].total() != std::size_t(FaceMesh::kPoints) * 3 || outputs[1].total() != 1)
    throw ModelError(model_->path + ": unexpected output sizes (not the 478-point FaceLandmarker v2 model?)");

  // The model's x, y are continuous pixels of the crop and z is depth in the same scale, smaller nearer the
  // camera: so z scales like x and y and is already positive away.
  const float* raw = outputs[0].ptr<float>();
  const double scale = double(roi.side) / kInputSize;
  FaceMesh mesh;
  mesh.points.resize(std::size_t(FaceMesh::kPoints) * 3);
  for (int i = 0; i < FaceMesh::kPoints; ++i) {
    const double x = raw[3 * i], y = raw[3 * i + 1];
    mesh.points[3 * i] = float(m[0] * x + m[1] * y + m[2]);
    mesh.points[3 * i + 1] = float(m[3] * x + m[4] * y + m[5]);
    mesh.points[3 * i + 2] = float(raw[3 * i + 2] * scale);
  }
  mesh.presence = 1.0f / (1.0f + std::exp(-outputs[1].ptr<float>()[0]));
  return mesh;
}

}  // namespace facelab::mediapipe478
