// LandmarkDetector: the C++ side of a landmark plugin instance (test plugin: plugins/test_detector.c).
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <functional>
#include <vector>

#include "facelab/error.h"
#include "facelab/plugin_host.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

const PluginHost& test_host() {
  static const PluginHost host({fs::path(FACELAB_TEST_PLUGINS) / "good", fs::path(FACELAB_TEST_PLUGINS) / "abi10"});
  return host;
}

struct Picture {
  std::vector<std::uint8_t> rgb = std::vector<std::uint8_t>(64 * 48 * 3, 128);
  RgbImageView view() const { return {64, 48, 64 * 3, rgb.data()}; }
};

TEST(LandmarkDetector, ReturnsThePluginsBoxes) {
  LandmarkDetector d(test_host(), "test_good");
  const auto boxes = d.detect(Picture().view());
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].x1, 10.0);
  EXPECT_EQ(boxes[0].y1, 20.0);
  EXPECT_FLOAT_EQ(boxes[0].score, 0.5);
}

TEST(LandmarkDetector, GrowsTheBoxArrayWhileThePluginSaysTruncated) {
  LandmarkDetector d(test_host(), "test_good");
  d.set_frame(100);  // the test plugin then reports 100 faces, more than the host's first array
  const auto boxes = d.detect(Picture().view());
  ASSERT_EQ(boxes.size(), 100u);
  EXPECT_EQ(boxes[99].x0, 99.0);
}

TEST(LandmarkDetector, SkipsSetFrameForAnAbi10Plugin) {
  LandmarkDetector d(test_host(), "test_abi10");
  d.set_frame(100);
  EXPECT_EQ(d.detect(Picture().view()).size(), 1u);
}

TEST(LandmarkDetector, PredictReturnsPointsConfidenceAndPresence) {
  LandmarkDetector d(test_host(), "test_good");
  const LandmarkPrediction p = d.predict(Picture().view(), FaceBox{1, 2, 11, 22, 0.75});
  EXPECT_EQ(p.points, (std::vector<float>{1, 2, 11, 2, 11, 22, 1, 22}));
  EXPECT_EQ(p.confidence, (std::vector<float>{0.25f, 0.25f, 0.25f, 0.25f}));
  ASSERT_TRUE(p.presence.has_value());
  EXPECT_FLOAT_EQ(*p.presence, 0.75f);
}

TEST(LandmarkDetector, PassesThePreviousPointsInTrackingMode) {
  LandmarkDetector d(test_host(), "test_good");
  const std::vector<float> previous{0, 1, 2, 3, 4, 5, 6, 7};
  const LandmarkPrediction p = d.predict(Picture().view(), FaceBox{1, 2, 11, 22, 1}, &previous);
  EXPECT_EQ(p.points, (std::vector<float>{1, 2, 3, 4, 5, 6, 7, 8}));
}

TEST(LandmarkDetector, RefusesPreviousPointsOfAnotherLayout) {
  LandmarkDetector d(test_host(), "test_good");
  const std::vector<float> previous(136, 0.0f);
  EXPECT_EQ(test::capture_error([&] { d.predict(Picture().view(), FaceBox{1, 2, 11, 22, 1}, &previous); }).kind(),
            ErrorKind::kUsage);
}

TEST(LandmarkDetector, CreateFailureIsAPluginErrorWithThePluginsText) {
  const Error e = test::capture_error([] { LandmarkDetector(test_host(), "test_good", {{"mode", "fail_create"}}); });
  EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
  EXPECT_NE(std::string(e.what()).find("'test_good'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("asked to fail in create"), std::string::npos) << e.what();
}

TEST(LandmarkDetector, DetectFailureIsAPluginErrorWithThePluginsText) {
  LandmarkDetector d(test_host(), "test_good", {{"mode", "fail_detect"}});
  const Error e = test::capture_error([&] { d.detect(Picture().view()); });
  EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
  EXPECT_NE(std::string(e.what()).find("detect failed"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("asked to fail in detect"), std::string::npos) << e.what();
}

TEST(LandmarkDetector, MakesARelativeConfigPathAbsoluteAgainstTheConfigFolder) {
  // The test plugin's model_id echoes its config's "path".
  const LandmarkDetector relative(test_host(), "test_good", {{"path", "roto/a.csv"}}, "/shots/s1");
  const LandmarkDetector absolute(test_host(), "test_good", {{"path", "/data/b.csv"}}, "/shots/s1");
  EXPECT_EQ(relative.model_id(), "/shots/s1/roto/a.csv");
  EXPECT_EQ(absolute.model_id(), "/data/b.csv");
}

TEST(LandmarkDetector, PluginLogLinesCarryTheLibraryName) {
  testing::internal::CaptureStderr();
  { const LandmarkDetector d(test_host(), "test_good"); }
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("test_good: created"), std::string::npos) << log;
}

TEST(LandmarkDetector, MovesOwnershipOfTheInstance) {
  LandmarkDetector a(test_host(), "test_good");
  LandmarkDetector b = std::move(a);
  EXPECT_EQ(b.detect(Picture().view()).size(), 1u);
}

}  // namespace
}  // namespace facelab
