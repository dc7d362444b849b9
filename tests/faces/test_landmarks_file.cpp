// facelab.landmarks/1 files and the CSV import: round trips and errors that name the file and key.
#include "facelab/landmarks_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// Two frames of a 3-point 2D layout: two faces (one with an actor, one with a missing point), then none.
LandmarkFile three_point_file() {
  LandmarkFile f;
  f.producer = {"test", "1.2.3", "abc123"};
  f.image_size = {176, 144};
  f.layout = "test3";
  f.point_count = 3;
  f.dimensions = 2;
  FaceLandmarks a;
  a.actor = "actor1";
  a.track = 0;
  a.box = {10.5, 20.25, 60.0 / 7.0 + 50, 90.1};
  a.presence = 0.1 + 0.2;
  a.points = {11.0 / 3.0, 22.5, 33.25, 1e-300, 55.5, 66.0};
  a.confidence = {1.0, 0.5, 1.0 / 3.0};
  FaceLandmarks b;
  b.track = 1;
  b.box = {100, 20, 150, 90};
  b.points = {101, 21, NAN, NAN, 149.75, 89.5};
  b.confidence = {0.9, 0.0, 0.8};
  f.frames = {{1, {a, b}}, {3, {}}};
  return f;
}

fs::path write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// A minimal valid file with `face` as the only face of frame 1.
std::string file_with_face(const std::string& face) {
  return R"({"format": "facelab.landmarks/1", "producer": {"plugin": "x"}, "image_size": [64, 48],
             "layout": "test2", "frames": [{"frame": 1, "faces": [)" + face + "]}]}";
}

TEST(LandmarksFile, RoundTripsEveryValueExactly) {
  const fs::path path = test::scratch_dir() / "landmarks.json";
  const LandmarkFile written = three_point_file();
  write_landmarks_file(path, written);
  const LandmarkFile read = read_landmarks_file(path);
  EXPECT_EQ(read.producer.plugin, "test");
  EXPECT_EQ(read.producer.version, "1.2.3");
  EXPECT_EQ(read.producer.model_sha256, "abc123");
  EXPECT_EQ(read.image_size, written.image_size);
  EXPECT_EQ(read.layout, "test3");
  EXPECT_EQ(read.point_count, 3);
  EXPECT_EQ(read.dimensions, 2);
  ASSERT_EQ(read.frames.size(), 2u);
  EXPECT_EQ(read.frames[1].frame, 3);
  EXPECT_TRUE(read.frames[1].faces.empty());
  ASSERT_EQ(read.frames[0].faces.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const FaceLandmarks& w = written.frames[0].faces[i];
    const FaceLandmarks& r = read.frames[0].faces[i];
    EXPECT_EQ(r.actor, w.actor);
    EXPECT_EQ(r.track, w.track);
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(same_bits(r.box[k], w.box[k])) << k;
    EXPECT_EQ(r.presence.has_value(), w.presence.has_value());
    if (w.presence) {
      EXPECT_TRUE(same_bits(*r.presence, *w.presence));
    }
    ASSERT_EQ(r.points.size(), w.points.size());
    for (std::size_t k = 0; k < w.points.size(); ++k)
      EXPECT_TRUE(std::isnan(w.points[k]) ? std::isnan(r.points[k]) : same_bits(r.points[k], w.points[k])) << k;
    ASSERT_EQ(r.confidence.size(), w.confidence.size());
    for (std::size_t k = 0; k < w.confidence.size(); ++k) EXPECT_TRUE(same_bits(r.confidence[k], w.confidence[k]));
  }
}

TEST(LandmarksFile, WritesAMissingPointAsNull) {
  const fs::path path = test::scratch_dir() / "landmarks.json";
  write_landmarks_file(path, three_point_file());
  const json::Value doc = json::parse_file(path);
  EXPECT_TRUE(doc["frames"][0]["faces"][1]["points"][1].is_null());
  EXPECT_TRUE(doc["frames"][0]["faces"][1]["actor"].is_null());
}

TEST(LandmarksFile, RoundTripsThreeDimensionalPoints) {
  const fs::path path = test::scratch_dir() / "landmarks.json";
  LandmarkFile f = three_point_file();
  f.dimensions = 3;
  f.frames = {{7, {f.frames[0].faces[0]}}};
  f.frames[0].faces[0].points = {1, 2, -3.5, 4, 5, 6, 7, 8, 9};
  write_landmarks_file(path, f);
  const LandmarkFile read = read_landmarks_file(path);
  EXPECT_EQ(read.dimensions, 3);
  EXPECT_EQ(read.frames[0].faces[0].points, f.frames[0].faces[0].points);
}

TEST(LandmarksFile, FindsAFrameByNumber) {
  const LandmarkFile f = three_point_file();
  ASSERT_NE(f.find(3), nullptr);
  EXPECT_EQ(f.find(3)->frame, 3);
  EXPECT_EQ(f.find(2), nullptr);
}

TEST(LandmarksFile, WriteRefusesAFaceWithTheWrongNumberOfPoints) {
  LandmarkFile f = three_point_file();
  f.frames[0].faces[1].points.pop_back();
  const Error e = test::capture_error([&] { write_landmarks_file(test::scratch_dir() / "x.json", f); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.frame_number(), 1);
}

TEST(LandmarksFile, MissingBoxNamesFileAndKey) {
  const fs::path path = write_text(test::scratch_dir() / "l.json",
                                   file_with_face(R"({"track": 0, "points": [[1, 2]], "confidence": [1]})"));
  const Error e = test::capture_error([&] { read_landmarks_file(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "frames[0].faces[0].box");
}

TEST(LandmarksFile, InvertedBoxIsAnError) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [5, 5, 1, 9], "points": [[1, 2]], "confidence": [1]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[0].box");
}

TEST(LandmarksFile, PointWithOneCoordinateNamesThePoint) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [0, 0, 9, 9], "points": [[1, 2], [3]], "confidence": [1, 1]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[0].points[1]");
}

TEST(LandmarksFile, MixedDimensionsAreAnError) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [0, 0, 9, 9], "points": [[1, 2], [3, 4, 5]], "confidence": [1, 1]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[0].points[1]");
}

TEST(LandmarksFile, FacesWithDifferentPointCountsAreAnError) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [0, 0, 9, 9], "points": [[1, 2]], "confidence": [1]},
                        {"track": 1, "box": [0, 0, 9, 9], "points": [[1, 2], [3, 4]], "confidence": [1, 1]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[1].points");
}

TEST(LandmarksFile, ConfidenceCountMustMatchThePoints) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [0, 0, 9, 9], "points": [[1, 2], [3, 4]], "confidence": [1]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[0].confidence");
}

TEST(LandmarksFile, MissingPointMustHaveConfidenceZero) {
  const fs::path path = write_text(
      test::scratch_dir() / "l.json",
      file_with_face(R"({"track": 0, "box": [0, 0, 9, 9], "points": [[1, 2], null], "confidence": [1, 0.5]})"));
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[0].faces[0].confidence[1]");
}

TEST(LandmarksFile, FramesMustIncrease) {
  const fs::path path = write_text(test::scratch_dir() / "l.json", R"({"format": "facelab.landmarks/1",
      "producer": {"plugin": "x"}, "image_size": [64, 48], "layout": "t",
      "frames": [{"frame": 4, "faces": []}, {"frame": 4, "faces": []}]})");
  EXPECT_EQ(test::capture_error([&] { read_landmarks_file(path); }).key_name(), "frames[1].frame");
}

TEST(LandmarksFile, AnotherFormatIsRefused) {
  const fs::path path = write_text(test::scratch_dir() / "l.json", R"({"format": "facelab.shot/1"})");
  const Error e = test::capture_error([&] { read_landmarks_file(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), path.string());
}

TEST(LandmarksCsv, GroupsPointsIntoOneFacePerActorAndFrame) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv",
                                   "frame,actor,point,u,v,confidence\n"
                                   "5,alice,0,10.5,20.5,1\n"
                                   "5,alice,2,30.5,40.5,0.5\n"
                                   "5,bob,1,100,50,1\n"
                                   "6,alice,0,11,21,1\n");
  const LandmarkFile f = read_landmarks_csv(path, "test3", 3, 2);
  ASSERT_EQ(f.frames.size(), 2u);
  ASSERT_EQ(f.frames[0].faces.size(), 2u);
  const FaceLandmarks& alice = f.frames[0].faces[0];
  EXPECT_EQ(alice.actor, "alice");
  EXPECT_EQ(alice.points[0], 10.5);
  EXPECT_TRUE(std::isnan(alice.points[2]));  // point 1 is not listed: missing
  EXPECT_EQ(alice.confidence, (std::vector<double>{1, 0, 0.5}));
  EXPECT_EQ(alice.box, (std::array<double, 4>{10.5, 20.5, 30.5, 40.5}));
  EXPECT_EQ(f.frames[0].faces[1].actor, "bob");
  EXPECT_EQ(f.frames[0].faces[1].track, 1);
  EXPECT_EQ(f.frames[1].frame, 6);
}

TEST(LandmarksCsv, ColumnsMayComeInAnyOrderAndConfidenceDefaultsToOne) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv", "v,u,point,frame\n20,10,0,1\n");
  const LandmarkFile f = read_landmarks_csv(path, "test1", 1, 2);
  EXPECT_EQ(f.frames[0].faces[0].points, (std::vector<double>{10, 20}));
  EXPECT_EQ(f.frames[0].faces[0].confidence, (std::vector<double>{1}));
  EXPECT_FALSE(f.frames[0].faces[0].actor.has_value());
}

TEST(LandmarksCsv, BadNumberNamesTheLine) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv", "frame,point,u,v\n1,0,1,2\n1,1,x,2\n");
  const Error e = test::capture_error([&] { read_landmarks_csv(path, "test3", 3, 2); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "line 3");
}

TEST(LandmarksCsv, PointOutsideTheLayoutIsAnError) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv", "frame,point,u,v\n1,3,1,2\n");
  EXPECT_EQ(test::capture_error([&] { read_landmarks_csv(path, "test3", 3, 2); }).key_name(), "line 2");
}

TEST(LandmarksCsv, ThreeDimensionalLayoutNeedsAZColumn) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv", "frame,point,u,v\n1,0,1,2\n");
  EXPECT_EQ(test::capture_error([&] { read_landmarks_csv(path, "test3", 3, 3); }).key_name(), "line 1");
}

TEST(LandmarksCsv, MissingRequiredColumnIsNamed) {
  const fs::path path = write_text(test::scratch_dir() / "roto.csv", "frame,point,u\n1,0,1\n");
  const Error e = test::capture_error([&] { read_landmarks_csv(path, "test3", 3, 2); });
  EXPECT_NE(std::string(e.what()).find("'v'"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace facelab
