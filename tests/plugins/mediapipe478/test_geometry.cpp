// The model-free parts of the pipeline: anchors, decoding, weighted suppression, face ROIs and crop maps.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "face_detector.h"
#include "face_mesh.h"

namespace facelab::mediapipe478 {
namespace {

constexpr float kPi = 3.14159265358979f;

FaceDetection candidate(Box box, float score) {
  FaceDetection d;
  d.box = box;
  d.score = score;
  d.keypoints[kRightEye] = {box.x0, box.y0};
  d.keypoints[kLeftEye] = {box.x1, box.y0};
  return d;
}

TEST(Mediapipe478Anchors, Are896CellCentresWithStride8ThenStride16) {
  const std::vector<Point2> anchors = ssd_anchors();
  ASSERT_EQ(anchors.size(), 896u);
  EXPECT_FLOAT_EQ(anchors[0].x, 0.5f / 16);
  EXPECT_FLOAT_EQ(anchors[1].x, 0.5f / 16);  // two anchors per stride-8 cell
  EXPECT_FLOAT_EQ(anchors[2].x, 1.5f / 16);
  EXPECT_FLOAT_EQ(anchors[32].y, 1.5f / 16);  // the second row of 16 cells
  EXPECT_FLOAT_EQ(anchors[512].x, 0.5f / 8);  // the stride-16 layers start
  EXPECT_FLOAT_EQ(anchors[517].x, 0.5f / 8);  // six anchors per cell
  EXPECT_FLOAT_EQ(anchors[518].x, 1.5f / 8);
  EXPECT_FLOAT_EQ(anchors[895].x, 7.5f / 8);
  EXPECT_FLOAT_EQ(anchors[895].y, 7.5f / 8);
}

TEST(Mediapipe478Decode, OffsetsBoxAndKeypointsFromTheAnchorInInputPixels) {
  const std::vector<Point2> anchors = {{0.25f, 0.5f}, {0.75f, 0.5f}};
  std::vector<float> regressors(2 * 16, 0.0f);
  regressors[0] = 12.8f;   // centre x: +0.1 of the input
  regressors[1] = -6.4f;   // centre y: -0.05
  regressors[2] = 32.0f;   // width 0.25
  regressors[3] = 64.0f;   // height 0.5
  regressors[4] = 128.0f;  // right eye x: +1
  const float logits[2] = {2.0f, -3.0f};
  const std::vector<FaceDetection> d = decode_detections(regressors.data(), logits, anchors, 0.5f);
  ASSERT_EQ(d.size(), 1u);  // sigmoid(-3) = 0.047 is below the threshold
  EXPECT_NEAR(d[0].score, 1 / (1 + std::exp(-2.0f)), 1e-6f);
  EXPECT_NEAR(d[0].box.x0, 0.35f - 0.125f, 1e-6f);
  EXPECT_NEAR(d[0].box.y1, 0.45f + 0.25f, 1e-6f);
  EXPECT_NEAR(d[0].keypoints[kRightEye].x, 1.25f, 1e-6f);
  EXPECT_NEAR(d[0].keypoints[kLeftEye].y, 0.5f, 1e-6f);
}

TEST(Mediapipe478WeightedNms, MergesOverlappingCandidatesIntoTheirScoreWeightedMean) {
  const std::vector<FaceDetection> merged =
      weighted_nms({candidate({0, 0, 10, 10}, 0.6f), candidate({2, 0, 12, 10}, 0.9f)}, 0.3f);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_FLOAT_EQ(merged[0].score, 0.9f);
  EXPECT_NEAR(merged[0].box.x0, (0.6f * 0 + 0.9f * 2) / 1.5f, 1e-5f);
  EXPECT_NEAR(merged[0].keypoints[kLeftEye].x, (0.6f * 10 + 0.9f * 12) / 1.5f, 1e-5f);
}

TEST(Mediapipe478WeightedNms, KeepsFacesThatOverlapLittleApartBestFirst) {
  // IoU of these two is 4/16 = 0.25, under the threshold.
  const std::vector<FaceDetection> faces =
      weighted_nms({candidate({0, 0, 10, 10}, 0.7f), candidate({6, 0, 16, 10}, 0.8f)}, 0.3f);
  ASSERT_EQ(faces.size(), 2u);
  EXPECT_FLOAT_EQ(faces[0].score, 0.8f);
  EXPECT_FLOAT_EQ(faces[0].box.x0, 6.0f);
  EXPECT_FLOAT_EQ(faces[1].box.x0, 0.0f);
}

TEST(Mediapipe478FaceRoi, FromADetectionIsCentredOnTheBoxAndTurnedByTheEyeLine) {
  FaceDetection d = candidate({10, 20, 50, 80}, 0.9f);
  d.keypoints[kRightEye] = {20, 40};
  d.keypoints[kLeftEye] = {40, 60};  // the eye line falls 45° to the image right
  const FaceRoi roi = roi_from_detection(d);
  EXPECT_FLOAT_EQ(roi.centre.x, 30.0f);
  EXPECT_FLOAT_EQ(roi.centre.y, 50.0f);
  EXPECT_FLOAT_EQ(roi.side, 90.0f);  // 1.5 × the longer side
  EXPECT_NEAR(roi.rotation, kPi / 4, 1e-6f);
}

TEST(Mediapipe478FaceRoi, FromLandmarksUsesTheirBoundsAndTheOuterEyeCorners) {
  std::vector<float> points(FaceMesh::kPoints * 3, 0.0f);
  for (int i = 0; i < FaceMesh::kPoints; ++i) {
    points[3 * i] = 100.0f + float(i % 41);   // x spans [100, 140]
    points[3 * i + 1] = 50.0f + float(i % 21);  // y spans [50, 70]
  }
  points[3 * kRightEyeOuterCorner] = 110, points[3 * kRightEyeOuterCorner + 1] = 60;
  points[3 * kLeftEyeOuterCorner] = 130, points[3 * kLeftEyeOuterCorner + 1] = 60 - 20 * std::tan(0.1f);
  const FaceRoi roi = roi_from_landmarks(points.data());
  EXPECT_FLOAT_EQ(roi.centre.x, 120.0f);
  EXPECT_FLOAT_EQ(roi.centre.y, 60.0f);
  EXPECT_FLOAT_EQ(roi.side, 60.0f);
  EXPECT_NEAR(roi.rotation, -0.1f, 1e-5f);
}

TEST(Mediapipe478CropToImage, MapsTheCropCentreToTheRoiCentreAndTurnsItsAxes) {
  const FaceRoi roi{{200, 100}, 128, kPi / 2};
  const std::array<double, 6> m = crop_to_image(roi, 256);
  const auto apply = [&](double x, double y) { return Point2{float(m[0] * x + m[1] * y + m[2]), float(m[3] * x + m[4] * y + m[5])}; };
  EXPECT_NEAR(apply(128, 128).x, 200, 1e-4);
  EXPECT_NEAR(apply(128, 128).y, 100, 1e-4);
  // A quarter turn: the crop's +x runs down the image, at half scale (128 px of image over 256 of crop).
  EXPECT_NEAR(apply(256, 128).x, 200, 1e-4);
  EXPECT_NEAR(apply(256, 128).y, 164, 1e-4);
  EXPECT_NEAR(apply(128, 0).x, 264, 1e-4);
}

TEST(Mediapipe478Iou, IsZeroForDisjointAndOneForEqualBoxes) {
  EXPECT_FLOAT_EQ(intersection_over_union({0, 0, 2, 2}, {0, 0, 2, 2}), 1.0f);
  EXPECT_FLOAT_EQ(intersection_over_union({0, 0, 2, 2}, {3, 0, 5, 2}), 0.0f);
  EXPECT_FLOAT_EQ(intersection_over_union({0, 0, 2, 2}, {1, 0, 3, 2}), 1.0f / 3);
}

TEST(Mediapipe478PyramidScales, PutTheSmallestFaceAt18PxThenHalveDownToTheWholeFrameLetterbox) {
  const std::vector<double> scales = pyramid_scales(1920, 1080, 36);
  ASSERT_EQ(scales.size(), 4u);
  EXPECT_DOUBLE_EQ(scales[0], 0.5);  // a 36 px face at 18 px
  EXPECT_DOUBLE_EQ(scales[1], 0.25);
  EXPECT_DOUBLE_EQ(scales[2], 0.125);
  EXPECT_DOUBLE_EQ(scales[3], 128.0 / 1920);  // not 0.0625: nothing between it and the letterbox
}

TEST(Mediapipe478PyramidScales, EnlargeAtMostTwiceForTheSmallestFaces) {
  EXPECT_DOUBLE_EQ(pyramid_scales(1920, 1080, 4).front(), 2.0);
}

TEST(Mediapipe478PyramidScales, AreTheLetterboxAloneWhenItShowsTheSmallestFaceAlready) {
  // A region of 3.2 face widths (the host's search around a face): the letterbox puts the face at 40 px.
  EXPECT_EQ(pyramid_scales(115, 115, 36), std::vector<double>{128.0 / 115});
}

}  // namespace
}  // namespace facelab::mediapipe478
