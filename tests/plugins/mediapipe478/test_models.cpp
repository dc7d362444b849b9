// The model pipeline (FaceDetector + FaceMesh478, linked directly) on real faces: the shared photographs
// against hand-checked reference faces, tracking against detection, and the carphone plate.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "face_detector.h"
#include "face_mesh.h"
#include "model_file.h"
#include "test_images.h"

namespace facelab::mediapipe478 {
namespace {

using test::Rgb8Image;

// The reference pipeline (data/make_reference.py) runs the same models under opencv-python's build of
// OpenCV 4.6; what differs is float rounding in another build, far below a pixel.
constexpr float kReferenceTolerancePx = 1.0f;

ImageView view(const Rgb8Image& image) { return {image.width, image.height, std::size_t(image.width) * 3, image.rgb.data()}; }

double mean_distance(const std::vector<float>& a, const std::vector<float>& b, double* max = nullptr) {
  double sum = 0, largest = 0;
  for (int i = 0; i < FaceMesh::kPoints; ++i) {
    const double d = std::hypot(a[3 * i] - b[3 * i], a[3 * i + 1] - b[3 * i + 1]);
    sum += d;
    largest = std::max(largest, d);
  }
  if (max) *max = largest;
  return sum / FaceMesh::kPoints;
}

class Mediapipe478Models : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = MEDIAPIPE478_MODEL_DIR;
    detector_ = std::make_unique<FaceDetector>(read_model_file(dir + "/face_detection_short_range.onnx"));
    mesh_ = std::make_unique<FaceMesh478>(read_model_file(dir + "/face_landmarks_detector.onnx"));
  }
  static void TearDownTestSuite() {
    detector_.reset();
    mesh_.reset();
  }
  static FaceDetector& detector() { return *detector_; }
  static FaceMesh478& mesh() { return *mesh_; }

 private:
  static std::unique_ptr<FaceDetector> detector_;
  static std::unique_ptr<FaceMesh478> mesh_;
};
std::unique_ptr<FaceDetector> Mediapipe478Models::detector_;
std::unique_ptr<FaceMesh478> Mediapipe478Models::mesh_;

class Mediapipe478StillImage : public Mediapipe478Models, public ::testing::WithParamInterface<std::string> {};

TEST_P(Mediapipe478StillImage, HasExactlyOneFaceAtTheReferenceBox) {
  const Rgb8Image image = test::shared_image(GetParam());
  const std::vector<FaceDetection> faces = detector().detect(view(image), 0.5f);
  ASSERT_EQ(faces.size(), 1u);
  const std::array<float, 4> box = test::reference_face(GetParam()).box;
  EXPECT_NEAR(faces[0].box.x0, box[0], kReferenceTolerancePx);
  EXPECT_NEAR(faces[0].box.y0, box[1], kReferenceTolerancePx);
  EXPECT_NEAR(faces[0].box.x1, box[2], kReferenceTolerancePx);
  EXPECT_NEAR(faces[0].box.y1, box[3], kReferenceTolerancePx);
}

TEST_P(Mediapipe478StillImage, KeyLandmarksMatchTheReference) {
  const Rgb8Image image = test::shared_image(GetParam());
  const std::vector<FaceDetection> faces = detector().detect(view(image), 0.5f);
  ASSERT_FALSE(faces.empty());
  const FaceMesh face = mesh().predict(view(image), roi_from_detection(faces[0]));
  EXPECT_GT(face.presence, 0.99f);
  for (const auto& [index, uv] : test::reference_face(GetParam()).points) {
    EXPECT_NEAR(face.points[3 * index], uv[0], kReferenceTolerancePx) << "point " << index;
    EXPECT_NEAR(face.points[3 * index + 1], uv[1], kReferenceTolerancePx) << "point " << index;
  }
}

TEST_P(Mediapipe478StillImage, EveryPointLiesOnTheHead) {
  // BlazeFace's box runs from the brows to the chin; the mesh also covers the forehead and the cheeks'
  // outline, within a quarter of the box's size around it.
  const Rgb8Image image = test::shared_image(GetParam());
  const std::array<float, 4> b = test::reference_face(GetParam()).box;
  const float margin = 0.25f * (b[2] - b[0]);
  const std::vector<FaceDetection> faces = detector().detect(view(image), 0.5f);
  ASSERT_FALSE(faces.empty());
  const FaceMesh face = mesh().predict(view(image), roi_from_detection(faces[0]));
  for (int i = 0; i < FaceMesh::kPoints; ++i) {
    EXPECT_GT(face.points[3 * i], b[0] - margin) << "point " << i;
    EXPECT_LT(face.points[3 * i], b[2] + margin) << "point " << i;
    EXPECT_GT(face.points[3 * i + 1], b[1] - margin) << "point " << i;
    EXPECT_LT(face.points[3 * i + 1], b[3] + margin) << "point " << i;
  }
}

TEST_P(Mediapipe478StillImage, TrackingFromItsOwnPointsStaysOnTheDetectedPoints) {
  // Three tracking steps on the same image: the crop moves from the detection's box to the landmarks' box,
  // so the points move a little, but they must not drift. Measured: mean 0.5–1.4 px, i.e. at most 0.5 % of
  // the face box's width; the bound is 1 % (mean) and 2.5 % (the worst point).
  const Rgb8Image image = test::shared_image(GetParam());
  const std::vector<FaceDetection> faces = detector().detect(view(image), 0.5f);
  ASSERT_FALSE(faces.empty());
  const FaceMesh detected = mesh().predict(view(image), roi_from_detection(faces[0]));
  FaceMesh tracked = detected;
  for (int step = 0; step < 3; ++step) tracked = mesh().predict(view(image), roi_from_landmarks(tracked.points.data()));
  double worst = 0;
  const double mean = mean_distance(tracked.points, detected.points, &worst);
  const double width = faces[0].box.width();
  std::printf("%s: tracked vs detected mean %.2f px, worst %.2f px (face box %.0f px)\n", GetParam().c_str(), mean,
              worst, width);
  EXPECT_GT(tracked.presence, 0.99f);
  EXPECT_LT(mean, 0.01 * width);
  EXPECT_LT(worst, 0.025 * width);
}

INSTANTIATE_TEST_SUITE_P(SharedImages, Mediapipe478StillImage, ::testing::Values("astronaut.png", "obama.jpg", "biden.jpg"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

TEST_F(Mediapipe478Models, DetectorFindsNoFaceInAFlatGreyImage) {
  const Rgb8Image grey{320, 240, std::vector<std::uint8_t>(320 * 240 * 3, 128)};
  EXPECT_TRUE(detector().detect(view(grey), 0.5f).empty());
}

TEST_F(Mediapipe478Models, DetectorFindsTheFaceInARegionAroundIt) {
  // A region letterboxes at its own scale: the face is 3× larger in the input than in the whole image.
  const Rgb8Image image = test::shared_image("astronaut.png");
  const std::array<float, 4> b = test::reference_face("astronaut.png").box;
  const std::vector<FaceDetection> faces = detector().detect(view(image), Box{b[0] - 60, b[1] - 40, b[2] + 40, b[3] + 60}, 0.5f);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_NEAR(faces[0].box.centre().x, (b[0] + b[2]) / 2, 3.0f);
  EXPECT_NEAR(faces[0].box.centre().y, (b[1] + b[3]) / 2, 3.0f);
}

TEST_F(Mediapipe478Models, CarphoneHasAFaceInAtLeast115Of120Frames) {
  // At its native 176×144: the face fills a third of the frame, which suits the short-range detector
  // without upsampling (the 256 crop upsamples the face anyway).
  const std::vector<Rgb8Image> frames = test::carphone_frames();
  ASSERT_EQ(frames.size(), 120u);
  int with_face = 0;
  for (const Rgb8Image& frame : frames) with_face += detector().detect(view(frame), 0.5f).size() == 1;
  std::printf("carphone: exactly one face in %d of %zu frames\n", with_face, frames.size());
  EXPECT_GE(with_face, 115);
}

// Mean absolute difference of the 8-bit values of two frames inside `box`: how much the image changed there.
double image_change(const Rgb8Image& a, const Rgb8Image& b, const Box& box) {
  const int x0 = std::max(0, int(box.x0)), y0 = std::max(0, int(box.y0));
  const int x1 = std::min(a.width, int(std::ceil(box.x1))), y1 = std::min(a.height, int(std::ceil(box.y1)));
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * a.width + x) * 3 + c;
        sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
      }
  return sum / (3.0 * (x1 - x0) * (y1 - y0));
}

TEST_F(Mediapipe478Models, CarphoneTrackedLandmarksHoldStillOnNearStaticFrames) {
  // Tracking as the host runs it: detect on the first frame (and when presence drops), then crop from the
  // previous frame's points. The near-static frames are chosen by the image alone: the 15 (of 119 frame
  // pairs) whose face region changed least (mean absolute 8-bit difference to the previous frame inside
  // the previous landmarks' box). Their landmark motion is jitter plus what little real motion there is.
  // Measured: mean 0.28 px, largest 0.37 px (the face is about 60 px wide); bounds 0.4 px and 0.6 px.
  constexpr std::size_t kStillFrames = 15;
  const std::vector<Rgb8Image> frames = test::carphone_frames();
  std::vector<float> previous;
  std::vector<std::array<double, 3>> changes;  // image change, landmark motion, frame
  for (std::size_t f = 0; f < frames.size(); ++f) {
    FaceMesh face;
    if (!previous.empty()) face = mesh().predict(view(frames[f]), roi_from_landmarks(previous.data()));
    if (previous.empty() || face.presence < 0.5f) {
      const std::vector<FaceDetection> faces = detector().detect(view(frames[f]), 0.5f);
      ASSERT_FALSE(faces.empty()) << "frame " << f;
      face = mesh().predict(view(frames[f]), roi_from_detection(faces[0]));
    }
    if (!previous.empty()) {
      const FaceRoi roi = roi_from_landmarks(previous.data());
      const float half = roi.side / 3;  // half the landmarks' box: the ROI is 1.5 × its longer side
      const Box region{roi.centre.x - half, roi.centre.y - half, roi.centre.x + half, roi.centre.y + half};
      changes.push_back({image_change(frames[f], frames[f - 1], region), mean_distance(face.points, previous), double(f)});
    }
    previous = face.points;
  }
  ASSERT_GE(changes.size(), kStillFrames);
  std::sort(changes.begin(), changes.end());
  double motion_sum = 0, motion_max = 0;
  for (std::size_t i = 0; i < kStillFrames; ++i) {
    std::printf("carphone frame %.0f: image change %.2f, landmark motion %.3f px\n", changes[i][2], changes[i][0],
                changes[i][1]);
    motion_sum += changes[i][1];
    motion_max = std::max(motion_max, changes[i][1]);
  }
  std::printf("carphone: %zu stillest frames, mean motion %.3f px, max %.3f px\n", kStillFrames,
              motion_sum / kStillFrames, motion_max);
  EXPECT_LT(motion_sum / kStillFrames, 0.4);
  EXPECT_LT(motion_max, 0.6);
}

}  // namespace
}  // namespace facelab::mediapipe478
