// dlib68 on faces far smaller than its HOG window: the shared photographs' faces pasted 40 px wide into a
// 1920×1080 plate over texture (tests/plugins/mediapipe478/group_plate.h). The whole frame does not show
// them to the detector at a size it finds; the region the host searches around a hint does, enlarged from
// the plate; and the points stay with those of the same face at full size.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "group_plate.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr float kFaceWidth = 40;
constexpr float kX = 1100, kY = 600;

struct SmallFace {
  test::RgbPlate plate;
  FaceBox placed;               // the full-size detection's box, shrunk and moved with the face
  std::vector<float> expected;  // the full-size points, shrunk and moved with the face
};

SmallFace small_face(LandmarkDetector& detector, const std::string& photo) {
  PlateSource source;
  source.path = test::shared_path("images/" + photo);
  Plates plates(source);
  const test::RgbPlate image{plates.width(), plates.height(), plates.frame_srgb8(plates.first_frame())};
  const RgbImageView view{image.width, image.height, std::size_t(image.width) * 3, image.rgb.data()};
  const std::vector<FaceBox> boxes = detector.detect(view);
  EXPECT_EQ(boxes.size(), 1u) << photo;
  const FaceBox& b = boxes.at(0);
  const LandmarkPrediction full = detector.predict(view, b);
  SmallFace face;
  face.plate = test::textured_background(1920, 1080, 3);
  const std::array<float, 4> box{float(b.x0), float(b.y0), float(b.x1), float(b.y1)};
  const std::array<float, 4> placed = test::paste_face(face.plate, image, box, kFaceWidth, kX, kY, 0);
  face.placed = {placed[0], placed[1], placed[2], placed[3], 1};
  const double s = kFaceWidth / (b.x1 - b.x0);
  for (std::size_t i = 0; i < full.points.size(); i += 2)
    face.expected.insert(face.expected.end(), {float(kX + s * (full.points[i] - b.x0)), float(kY + s * (full.points[i + 1] - b.y0))});
  return face;
}

class Dlib68SmallFace : public testing::TestWithParam<std::string> {
 protected:
  const PluginHost host_{{FACELAB_TEST_PLUGIN_DIR}};
  LandmarkDetector detector_{host_, "dlib68"};
};

// The negative control: the HOG window is 80 px and a 1080p frame is not enlarged.
TEST(Dlib68SmallFaceInTheWholeFrame, IsNotFound) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  LandmarkDetector detector(host, "dlib68");
  const SmallFace face = small_face(detector, "astronaut.png");
  EXPECT_TRUE(detector.detect({1920, 1080, 1920 * 3, face.plate.rgb.data()}).empty());
}

// Measured: 0.46, 0.52 and 0.60 px (1.1-1.5 % of the width) for the three photographs.
TEST_P(Dlib68SmallFace, IsFoundInTheRegionAroundItAndItsPointsStayWithTheFullSizeOnes) {
  const SmallFace face = small_face(detector_, GetParam());
  const RgbImageView view{1920, 1080, 1920 * 3, face.plate.rgb.data()};
  const double half = 1.6 * kFaceWidth, cx = 0.5 * (face.placed.x0 + face.placed.x1),
               cy = 0.5 * (face.placed.y0 + face.placed.y1);
  const std::vector<FaceBox> boxes = detector_.detect(view, FaceBox{cx - half, cy - half, cx + half, cy + half, 1});
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(0.5 * (boxes[0].x0 + boxes[0].x1), cx, 0.1 * kFaceWidth);
  EXPECT_NEAR(boxes[0].x1 - boxes[0].x0, kFaceWidth, 0.2 * kFaceWidth);
  const LandmarkPrediction p = detector_.predict(view, boxes[0]);
  double sum = 0;
  for (std::size_t i = 0; i < p.points.size(); i += 2)
    sum += std::hypot(p.points[i] - face.expected[i], p.points[i + 1] - face.expected[i + 1]);
  const double mean = sum / (p.points.size() / 2);
  std::printf("%s at %.0f px: points %.2f px (%.1f%% of the width) from the full-size ones\n", GetParam().c_str(),
              kFaceWidth, mean, 100 * mean / kFaceWidth);
  EXPECT_LT(mean, 0.025 * kFaceWidth);
}

INSTANTIATE_TEST_SUITE_P(SharedImages, Dlib68SmallFace, ::testing::Values("astronaut.png", "obama.jpg", "biden.jpg"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

}  // namespace
}  // namespace facelab
