// FaceLandmarker v2's 478-point face mesh (MediaPipe; shared/models/mediapipe/README.md §2–3) on OpenCV's
// dnn: a square, rotation-normalised 256×256 crop around a face ROI — from a BlazeFace detection or from
// the previous frame's landmarks — in, 478 (x, y, z) points and a face presence probability out.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "face_detector.h"

namespace facelab::mediapipe478 {

// A square region of the image, rotated by `rotation` radians (from image +x towards image +y, i.e.
// clockwise on screen) about its centre, so that the eyes lie level in the crop.
struct FaceRoi {
  Point2 centre;
  float side = 0;
  float rotation = 0;
};

// The mesh points that steer the crop: the eyes' outer corners on the image left and right of a frontal
// face (the subject's right and left eye).
constexpr int kRightEyeOuterCorner = 33;
constexpr int kLeftEyeOuterCorner = 263;

// From a detection: its box centre, the eye-to-eye rotation, 1.5 × the box's longer side.
FaceRoi roi_from_detection(const FaceDetection& detection);
// From landmarks (478 × 3 floats, image pixels): the centre of their bounding box, the rotation from
// point 33 to point 263, 1.5 × the box's longer side.
FaceRoi roi_from_landmarks(const float* points);
// From a bare box when no eye positions are known: upright, 1.5 × the longer side.
FaceRoi roi_from_box(const Box& box);

// The affine map [a b c; d e f] from continuous coordinates of an n×n crop of `roi` to continuous image
// coordinates: image = centre + R(rotation) · (side / n) · (p − (n/2, n/2)).
std::array<double, 6> crop_to_image(const FaceRoi& roi, int n);

struct FaceMesh {
  static constexpr int kPoints = 478;
  // kPoints × (u, v, z): continuous image pixels, and z the relative depth in image pixels, positive away
  // from the camera (origin near the head's centre).
  std::vector<float> points;
  float presence = 0;  // sigmoid of the model's face flag: the probability that the crop holds a face
};

class FaceMesh478 {
 public:
  static constexpr int kInputSize = 256;

  // Throws ModelError naming the file when OpenCV cannot load it.
  explicit FaceMesh478(const ModelFile& model);
  ~FaceMesh478();
  FaceMesh478(FaceMesh478&&) noexcept;
  FaceMesh478& operator=(FaceMesh478&&) noexcept;

  // Landmarks of the face in `roi`; outside the image the crop reads black, as MediaPipe pads it.
  FaceMesh predict(const ImageView& image, const FaceRoi& roi);

 private:
  struct Model;
  std::unique_ptr<Model> model_;
};

}  // namespace facelab::mediapipe478
