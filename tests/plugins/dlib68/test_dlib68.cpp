// dlib68 on real faces: the shared photographs against hand-placed references (tests/plugins/data), and
// the carphone plate, loaded through the plugin host as facelab_batch loads it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "facelab/error.h"
#include "facelab/json.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "support/test_support.h"

namespace facelab {
namespace {

const PluginHost& host() {
  static const PluginHost h({FACELAB_TEST_PLUGIN_DIR});
  return h;
}

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  RgbImageView view() const { return {width, height, static_cast<std::size_t>(width) * 3, rgb.data()}; }
};

Frame read_still(const std::string& shared) {
  PlateSource source;
  source.path = test::shared_path(shared);
  Plates plates(source);
  return {plates.width(), plates.height(), plates.frame_srgb8(plates.first_frame())};
}

double iou(const FaceBox& a, const std::vector<double>& b) {
  const double w = std::min(a.x1, b[2]) - std::max(a.x0, b[0]);
  const double h = std::min(a.y1, b[3]) - std::max(a.y0, b[1]);
  if (w <= 0 || h <= 0) return 0;
  return w * h / ((a.x1 - a.x0) * (a.y1 - a.y0) + (b[2] - b[0]) * (b[3] - b[1]) - w * h);
}

std::vector<json::Value> references() {
  const json::Value doc = json::parse_file(FACELAB_TEST_REFERENCES);
  return {doc["images"].begin(), doc["images"].end()};
}

LandmarkDetector& detector() {
  static LandmarkDetector d(host(), "dlib68");
  return d;
}

class Dlib68OnPhotographs : public testing::TestWithParam<json::Value> {};

TEST_P(Dlib68OnPhotographs, FindsExactlyOneFaceOverTheReferenceBox) {
  const json::Value& ref = GetParam();
  const Frame image = read_still(ref["image"]);
  const auto boxes = detector().detect(image.view());
  ASSERT_EQ(boxes.size(), 1u);
  const double overlap = iou(boxes[0], ref["box"].get<std::vector<double>>());
  std::cout << ref["image"].get<std::string>() << ": box IoU with the reference " << overlap << "\n";
  // IoU >= 0.5 is the usual criterion of a correct detection (PASCAL VOC); dlib's boxes are squares from the
  // forehead down, the references brow to chin, so they never coincide.
  EXPECT_GE(overlap, 0.5);
}

TEST_P(Dlib68OnPhotographs, PlacesTheKeyPointsWithinTheTolerance) {
  const json::Value& ref = GetParam();
  const Frame image = read_still(ref["image"]);
  const auto boxes = detector().detect(image.view());
  ASSERT_FALSE(boxes.empty());
  const LandmarkPrediction p = detector().predict(image.view(), boxes[0]);
  ASSERT_EQ(p.points.size(), 136u);
  const double tolerance = ref["tolerance_px"].get<double>();
  double worst = 0;
  for (const auto& [index, uv] : ref["points"].items()) {
    const int i = std::stoi(index);
    const double d = std::hypot(p.points[2 * i] - uv[0].get<double>(), p.points[2 * i + 1] - uv[1].get<double>());
    worst = std::max(worst, d);
    EXPECT_LE(d, tolerance) << ref["image"] << " point " << i;
  }
  std::cout << ref["image"].get<std::string>() << ": worst key point error " << worst << " px (tolerance "
            << tolerance << ")\n";
}

TEST_P(Dlib68OnPhotographs, PutsAll68PointsOnTheFace) {
  // Every point inside the reference face box grown by a fifth of its size on each side (the jaw line runs
  // along the box's edges).
  const json::Value& ref = GetParam();
  const Frame image = read_still(ref["image"]);
  const auto boxes = detector().detect(image.view());
  ASSERT_FALSE(boxes.empty());
  const LandmarkPrediction p = detector().predict(image.view(), boxes[0]);
  const auto b = ref["box"].get<std::vector<double>>();
  const double mx = 0.2 * (b[2] - b[0]), my = 0.2 * (b[3] - b[1]);
  for (int i = 0; i < 68; ++i) {
    EXPECT_GT(p.points[2 * i], b[0] - mx) << i;
    EXPECT_LT(p.points[2 * i], b[2] + mx) << i;
    EXPECT_GT(p.points[2 * i + 1], b[1] - my) << i;
    EXPECT_LT(p.points[2 * i + 1], b[3] + my) << i;
    EXPECT_EQ(p.confidence[i], 1.0f) << i;
  }
  ASSERT_TRUE(p.presence.has_value());
  EXPECT_GT(*p.presence, 0.5f);
}

TEST_P(Dlib68OnPhotographs, TrackingFromItsOwnPointsKeepsThemInPlace) {
  // Tracking mode on the same image: the box made from the points must lead back to about the same points.
  const json::Value& ref = GetParam();
  const Frame image = read_still(ref["image"]);
  const auto boxes = detector().detect(image.view());
  ASSERT_FALSE(boxes.empty());
  const LandmarkPrediction detected = detector().predict(image.view(), boxes[0]);
  const LandmarkPrediction tracked = detector().predict(image.view(), boxes[0], &detected.points);
  double mean = 0;
  for (int i = 0; i < 68; ++i)
    mean += std::hypot(tracked.points[2 * i] - detected.points[2 * i],
                       tracked.points[2 * i + 1] - detected.points[2 * i + 1]) / 68;
  std::cout << ref["image"].get<std::string>() << ": tracking moved the points by " << mean << " px on average\n";
  EXPECT_LE(mean, 0.5 * ref["tolerance_px"].get<double>());
  EXPECT_FALSE(tracked.presence.has_value());
}

INSTANTIATE_TEST_SUITE_P(SharedImages, Dlib68OnPhotographs, testing::ValuesIn(references()),
                         [](const testing::TestParamInfo<json::Value>& info) {
                           const std::string image = info.param["image"];
                           return image.substr(image.find('/') + 1, image.find('.') - image.find('/') - 1);
                         });

TEST(Dlib68OnCarphone, FindsAFaceInAtLeast115Of120Frames) {
  PlateSource source;
  source.path = test::shared_path("plates/carphone/carphone.mp4");
  Plates plates(source);
  int with_face = 0;
  std::vector<int> missed;
  for (int frame = plates.first_frame(); frame <= plates.last_frame(); ++frame) {
    const std::vector<std::uint8_t> rgb = plates.frame_srgb8(frame);
    const RgbImageView view{plates.width(), plates.height(), static_cast<std::size_t>(plates.width()) * 3, rgb.data()};
    if (detector().detect(view).empty()) missed.push_back(frame);
    else ++with_face;
  }
  std::cout << "carphone: a face in " << with_face << " of " << plates.frame_count() << " frames; missed:";
  for (int f : missed) std::cout << " " << f;
  std::cout << "\n";
  EXPECT_EQ(plates.frame_count(), 120);
  EXPECT_GE(with_face, 115);
}

TEST(Dlib68, UnreadableModelIsAPluginErrorNamingTheFile) {
  try {
    LandmarkDetector d(host(), "dlib68", {{"model", "/nonexistent/shape_predictor.dat"}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/shape_predictor.dat"), std::string::npos) << e.what();
  }
}

TEST(Dlib68, BadUpsampleIsRefused) {
  try {
    LandmarkDetector d(host(), "dlib68", {{"upsample", 0}});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("upsample"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace facelab
