// The file plugin gives back exactly what a landmark file holds, frame by frame, through the plugin host.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "facelab/error.h"
#include "facelab/landmarks_file.h"
#include "facelab/plugin_host.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

const PluginHost& host() {
  static const PluginHost h({FACELAB_TEST_PLUGIN_DIR});
  return h;
}

struct Picture {
  int width, height;
  std::vector<std::uint8_t> rgb;
  Picture(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  RgbImageView view() const { return {width, height, static_cast<std::size_t>(width) * 3, rgb.data()}; }
};

FaceLandmarks face_at(double x, double y, int track) {
  FaceLandmarks f;
  f.track = track;
  f.box = {x, y, x + 40.25, y + 50.5};
  f.presence = 0.875;
  for (int i = 0; i < 68; ++i) {
    f.points.push_back(x + i * 0.5 + 0.25);
    f.points.push_back(y + i * 0.75);
    f.confidence.push_back(i % 2 ? 1.0 : 0.5);
  }
  f.points[2 * 7] = f.points[2 * 7 + 1] = std::nan("");  // point 7 missing
  f.confidence[7] = 0.0;
  return f;
}

// Frame 3: two faces; frame 5: one.
fs::path written_file() {
  LandmarkFile file;
  file.producer = {"dlib68", "1.0.0", "abc"};
  file.image_size = {176, 144};
  file.layout = "ibug68";
  file.point_count = 68;
  file.dimensions = 2;
  file.frames = {{3, {face_at(10, 20, 0), face_at(100, 30, 1)}}, {5, {face_at(12, 22, 0)}}};
  const fs::path path = test::scratch_dir() / "landmarks.json";
  write_landmarks_file(path, file);
  return path;
}

TEST(FilePlugin, ReturnsTheBoxesOfTheCurrentFrame) {
  LandmarkDetector d(host(), "file", {{"path", written_file().string()}});
  d.set_frame(3);
  const auto boxes = d.detect(Picture(176, 144).view());
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[1].x0, 100.0);
  EXPECT_EQ(boxes[1].y1, 80.5);
  EXPECT_FLOAT_EQ(boxes[1].score, 0.875f);
}

TEST(FilePlugin, ReturnsExactlyThePointsOfTheFace) {
  const fs::path path = written_file();
  const LandmarkFile file = read_landmarks_file(path);
  LandmarkDetector d(host(), "file", {{"path", path.string()}});
  d.set_frame(3);
  const Picture image(176, 144);
  for (const auto& box : d.detect(image.view())) {
    const LandmarkPrediction p = d.predict(image.view(), box);
    const FaceLandmarks& expected = file.find(3)->faces[box.x0 < 50 ? 0 : 1];
    for (int i = 0; i < 136; ++i) {
      if (std::isnan(expected.points[i])) EXPECT_TRUE(std::isnan(p.points[i])) << i;
      else EXPECT_EQ(p.points[i], static_cast<float>(expected.points[i])) << i;
    }
    for (int i = 0; i < 68; ++i) EXPECT_EQ(p.confidence[i], static_cast<float>(expected.confidence[i])) << i;
    EXPECT_EQ(p.presence, 0.875f);
  }
}

TEST(FilePlugin, FrameWithoutAnEntryHasNoFaces) {
  LandmarkDetector d(host(), "file", {{"path", written_file().string()}});
  d.set_frame(4);
  EXPECT_TRUE(d.detect(Picture(176, 144).view()).empty());
}

TEST(FilePlugin, BoxOverNoFaceGetsPresenceZero) {
  LandmarkDetector d(host(), "file", {{"path", written_file().string()}});
  d.set_frame(5);
  const LandmarkPrediction p = d.predict(Picture(176, 144).view(), FaceBox{150, 100, 170, 140, 1});
  EXPECT_EQ(p.presence, 0.0f);
  EXPECT_EQ(p.confidence[0], 0.0f);
}

TEST(FilePlugin, WithoutAFrameNumberDetectIsAnError) {
  LandmarkDetector d(host(), "file", {{"path", written_file().string()}});
  const Error e = test::capture_error([&] { d.detect(Picture(176, 144).view()); });
  EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
  EXPECT_NE(std::string(e.what()).find("set_frame"), std::string::npos) << e.what();
}

TEST(FilePlugin, ImageOfAnotherSizeIsAnError) {
  LandmarkDetector d(host(), "file", {{"path", written_file().string()}});
  d.set_frame(3);
  const Error e = test::capture_error([&] { d.detect(Picture(352, 288).view()); });
  EXPECT_NE(std::string(e.what()).find("176x144"), std::string::npos) << e.what();
}

TEST(FilePlugin, FileOfAnotherLayoutIsRefused) {
  const Error e = test::capture_error([&] { LandmarkDetector(host(), "file_mediapipe478", {{"path", written_file().string()}}); });
  EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
  EXPECT_NE(std::string(e.what()).find("ibug68"), std::string::npos) << e.what();
}

TEST(FilePlugin, BrokenFileIsAPluginErrorNamingItAndTheKey) {
  const fs::path path = test::scratch_dir() / "bad.json";
  std::ofstream(path) << R"({"format": "facelab.landmarks/1", "producer": {"plugin": "x"}, "layout": "ibug68",
                           "frames": []})";
  const Error e = test::capture_error([&] { LandmarkDetector(host(), "file", {{"path", path.string()}}); });
  EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("image_size"), std::string::npos) << e.what();
}

TEST(FilePlugin, MissingPathIsAnError) {
  const Error e = test::capture_error([] { LandmarkDetector(host(), "file"); });
  EXPECT_NE(std::string(e.what()).find("'path'"), std::string::npos) << e.what();
}

TEST(FilePlugin, ReadsTheCsvForm) {
  const fs::path path = test::scratch_dir() / "roto.csv";
  std::ofstream(path) << "frame,actor,point,u,v,confidence\n8,alice,0,10.5,20.5,1\n8,alice,67,30.5,40.5,0.5\n";
  LandmarkDetector d(host(), "file", {{"path", path.string()}});
  d.set_frame(8);
  const Picture image(176, 144);
  const auto boxes = d.detect(image.view());
  ASSERT_EQ(boxes.size(), 1u);
  const LandmarkPrediction p = d.predict(image.view(), boxes[0]);
  EXPECT_EQ(p.points[134], 30.5f);
  EXPECT_EQ(p.confidence[67], 0.5f);
  EXPECT_EQ(p.confidence[1], 0.0f);
}

}  // namespace
}  // namespace facelab
