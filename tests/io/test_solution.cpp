#include "facelab/solution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {


bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

Light test_light(double scale) {
  Light light(9);
  for (int k = 0; k < 9; ++k) light[k] = {scale / (k + 1), scale / (k + 3), scale / (k + 7)};
  return light;
}

// One actor with two expressions and four frames: ok, ok with per-frame light, occluded, failed.
Solution test_solution() {
  Solution s;
  s.shot = "../shot.json";
  s.camera.fx = 1000.0 / 3.0;
  s.camera.fy = 0.1 + 0.2;
  s.camera.cx = 88.0;
  s.camera.cy = 72.0;
  s.camera.width = 176;
  s.camera.height = 144;
  s.camera.distortion = Distortion{-0.1, 1e-300};
  SolvedActor a;
  a.name = "actor1";
  a.rig = "../../assets/ict-facekit/rig.json";
  a.rig_hash = "0123456789abcdef";
  a.expressions = {"browDown_L", "jawOpen"};
  a.identity = {0.1, -2.0 / 3.0, 5e-324};
  a.albedo = "actor1.albedo.exr";
  a.specular = 0.7;
  a.light = test_light(std::acos(-1.0));
  a.key = KeyLight{{0.0f, 0.6f, -0.8f}, {0.9f, 0.8f, 0.7f}};

  SolvedFrame ok;
  ok.frame = 1;
  ok.pose = Pose{{0.1 + 0.2, -1.0 / 7.0, 1e-17}, {0.5, -3.25, 60.000000000000007}};
  ok.weights = {1.0 / 3.0, 0.7};
  ok.cost = 0.012;
  ok.landmark_error_px = 0.7;
  SolvedFrame lit = ok;
  lit.frame = 2;
  lit.light = test_light(0.3);
  lit.key = KeyLight{{-0.6f, 0.0f, -0.8f}, {0.25f, 0.0f, 1.5f}};
  SolvedFrame occluded;
  occluded.frame = 3;
  occluded.status = FrameStatus::kOccluded;
  SolvedFrame failed;
  failed.frame = 4;
  failed.status = FrameStatus::kFailed;
  failed.reason = "landmark init did not converge";
  a.frames = {ok, lit, occluded, failed};
  s.actors.push_back(a);
  return s;
}

// Writes the test solution, lets `edit` break its JSON, and writes it back by hand.
fs::path write_edited(const std::function<void(json::Value&)>& edit) {
  const fs::path path = test::scratch_dir() / "solution.json";
  write_solution(path, test_solution());
  json::Value doc = json::parse_file(path);
  edit(doc);
  write_file_atomic(path, json::dump(doc));
  return path;
}

json::Value& frame_json(json::Value& doc, int index) { return doc["actors"][0]["frames"][index]; }

}  // namespace

TEST(SolutionFile, RoundTripKeepsEveryDoubleBitExact) {
  const fs::path path = test::scratch_dir() / "solution.json";
  const Solution in = test_solution();
  write_solution(path, in);
  const Solution out = read_solution(path);

  EXPECT_EQ(out.shot, in.shot);
  EXPECT_EQ(out.producer, in.producer);
  EXPECT_TRUE(same_bits(out.camera.fx, in.camera.fx));
  EXPECT_TRUE(same_bits(out.camera.fy, in.camera.fy));
  ASSERT_TRUE(out.camera.distortion.has_value());
  EXPECT_TRUE(same_bits(out.camera.distortion->k2, 1e-300));
  ASSERT_EQ(out.actors.size(), 1u);
  const SolvedActor& a = out.actors[0];
  EXPECT_EQ(a.name, "actor1");
  EXPECT_EQ(a.rig, in.actors[0].rig);
  EXPECT_EQ(a.rig_hash, in.actors[0].rig_hash);
  EXPECT_EQ(a.expressions, in.actors[0].expressions);
  EXPECT_EQ(a.albedo, in.actors[0].albedo);
  EXPECT_TRUE(same_bits(a.specular, 0.7));
  ASSERT_EQ(a.identity.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(a.identity[i], in.actors[0].identity[i])) << i;
  ASSERT_TRUE(a.light.has_value());
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(same_bits((*a.light)[k][c], (*in.actors[0].light)[k][c]));
  ASSERT_EQ(a.frames.size(), 4u);
  const SolvedFrame& f = a.frames[0];
  ASSERT_TRUE(f.pose.has_value());
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(same_bits(f.pose->rotation[i], in.actors[0].frames[0].pose->rotation[i])) << i;
    EXPECT_TRUE(same_bits(f.pose->translation[i], in.actors[0].frames[0].pose->translation[i])) << i;
  }
  EXPECT_TRUE(same_bits(f.weights[0], 1.0 / 3.0));
  EXPECT_TRUE(same_bits(*f.cost, 0.012));
  EXPECT_TRUE(same_bits(*f.landmark_error_px, 0.7));
  EXPECT_FALSE(f.light.has_value());
  EXPECT_TRUE(a.frames[1].light.has_value());
  EXPECT_EQ(a.frames[3].status, FrameStatus::kFailed);
  EXPECT_EQ(a.frames[3].reason, "landmark init did not converge");
}

TEST(SolutionFile, RoundTripKeepsTheActorsAndTheFramesKeyLights) {
  const fs::path path = test::scratch_dir() / "solution.json";
  const Solution in = test_solution();
  write_solution(path, in);
  const SolvedActor a = read_solution(path).actors[0];
  const auto expect_key = [](const std::optional<KeyLight>& out, const KeyLight& expected, const char* which) {
    ASSERT_TRUE(out.has_value()) << which;
    for (int c = 0; c < 3; ++c) {
      // Normalised again on reading: an already unit direction moves by no more than float rounding.
      EXPECT_FLOAT_EQ(out->direction[c], expected.direction[c]) << which << " direction " << c;
      EXPECT_EQ(out->radiance[c], expected.radiance[c]) << which << " radiance " << c;
    }
  };
  expect_key(a.key, *in.actors[0].key, "the actor's");
  expect_key(a.frames[1].key, *in.actors[0].frames[1].key, "frame 2's");
  EXPECT_FALSE(a.frames[0].key.has_value()) << "a frame without a key reads back without one";
}

TEST(SolutionFile, KeyDirectionIsNormalisedOnReading) {
  const fs::path path = write_edited([](json::Value& d) { d["actors"][0]["key"]["direction"] = {0.0, 3.0, -4.0}; });
  const KeyLight key = *read_solution(path).actors[0].key;
  EXPECT_FLOAT_EQ(key.direction[0], 0.0f);
  EXPECT_FLOAT_EQ(key.direction[1], 0.6f);
  EXPECT_FLOAT_EQ(key.direction[2], -0.8f);
}

TEST(SolutionFile, ZeroKeyDirectionNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { d["actors"][0]["key"]["direction"] = {0.0, 0.0, 0.0}; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].key.direction");
}

TEST(SolutionFile, KeyDirectionOfTwoNumbersNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 1)["key"]["direction"].erase(2); });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].key.direction");
}

TEST(SolutionFile, NegativeKeyRadianceNamesTheChannel) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 1)["key"]["radiance"][1] = -0.1; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].key.radiance[1]");
}

TEST(SolutionFile, DoublesAreWrittenWithAllSignificantDigits) {
  const fs::path path = test::scratch_dir() / "solution.json";
  write_solution(path, test_solution());
  EXPECT_NE(read_text_file(path).find("0.30000000000000004"), std::string::npos);
}

TEST(SolutionFile, FramesThatAreNotOkHaveNullPoseAndWeights) {
  const fs::path path = test::scratch_dir() / "solution.json";
  write_solution(path, test_solution());
  const json::Value doc = json::parse_file(path);
  const json::Value& occluded = doc["actors"][0]["frames"][2];
  EXPECT_EQ(occluded["status"], "occluded");
  EXPECT_TRUE(occluded["pose"].is_null());
  EXPECT_TRUE(occluded["weights"].is_null());
  const SolvedFrame* f = read_solution(path).actors[0].find_frame(3);
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->pose.has_value());
  EXPECT_TRUE(f->weights.empty());
}

TEST(SolutionFile, MatrixIsRotationThenRigToCameraAxesAndTranslation) {
  const fs::path path = test::scratch_dir() / "solution.json";
  const Solution s = test_solution();
  write_solution(path, s);
  const json::Value m = json::parse_file(path)["actors"][0]["frames"][0]["pose"]["matrix"];
  const Pose& pose = *s.actors[0].frames[0].pose;
  const Mat3 r = pose.matrix();
  ASSERT_EQ(m.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(m[i][j].get<double>(), r[i][j]);
    EXPECT_EQ(m[i][3].get<double>(), pose.translation[i]);
  }
}

TEST(SolutionFile, FindsActorsAndFramesByName) {
  const Solution s = test_solution();
  ASSERT_NE(s.find_actor("actor1"), nullptr);
  EXPECT_EQ(s.find_actor("actor2"), nullptr);
  EXPECT_EQ(s.find_actor("actor1")->find_frame(2)->frame, 2);
  EXPECT_EQ(s.find_actor("actor1")->find_frame(9), nullptr);
}

TEST(SolutionFile, WeightCountDifferingFromExpressionsNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 1)["weights"].push_back(0.5); });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].weights");
  EXPECT_NE(e.message().find("count differs from expressions"), std::string::npos);
}

TEST(SolutionFile, OkFrameWithoutPoseNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 0)["pose"] = nullptr; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[0].pose");
}

TEST(SolutionFile, NotOkFrameWithAPoseNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 2)["pose"] = frame_json(d, 0)["pose"]; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[2].pose");
}

TEST(SolutionFile, LightThatIsNotNineByThreeNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 1)["light"].erase(8); });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].light");
}

TEST(SolutionFile, LightRowWithTwoChannelsNamesTheRow) {
  const fs::path path = write_edited([](json::Value& d) { d["actors"][0]["light"][4].erase(2); });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "actors[0].light[4]");
}

TEST(SolutionFile, DuplicateFrameNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 1)["frame"] = 1; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].frame");
}

TEST(SolutionFile, UnknownStatusNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 3)["status"] = "crashed"; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_EQ(e.key_name(), "actors[0].frames[3].status");
}

TEST(SolutionFile, MatrixThatDisagreesWithThePoseNamesTheKey) {
  const fs::path path = write_edited([](json::Value& d) { frame_json(d, 0)["pose"]["matrix"][2][3] = 61.0; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[0].pose.matrix");
}

TEST(SolutionFile, WrongFormatNameIsRefused) {
  const fs::path path = write_edited([](json::Value& d) { d["format"] = "facelab.shot/1"; });
  const Error e = test::capture_error([&] { read_solution(path); });
  EXPECT_EQ(e.key_name(), "format");
}

TEST(SolutionFile, WritingANonFiniteValueNamesTheKey) {
  Solution s = test_solution();
  s.actors[0].frames[1].weights[1] = std::nan("");
  const fs::path path = test::scratch_dir() / "solution.json";
  const Error e = test::capture_error([&] { write_solution(path, s); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[1].weights[1]");
  EXPECT_FALSE(fs::exists(path));
}

TEST(SolutionFile, WritingWrongWeightCountNamesTheKey) {
  Solution s = test_solution();
  s.actors[0].frames[0].weights.pop_back();
  const Error e = test::capture_error([&] { write_solution(test::scratch_dir() / "solution.json", s); });
  EXPECT_EQ(e.key_name(), "actors[0].frames[0].weights");
}

TEST(SolutionFile, OverwriteLeavesNoTemporaryFiles) {
  const fs::path dir = test::scratch_dir();
  write_solution(dir / "solution.json", test_solution());
  write_solution(dir / "solution.json", test_solution());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(FrameStatusName, UnknownTextIsAFormatError) {
  EXPECT_EQ(parse_frame_status("no_face"), FrameStatus::kNoFace);
  EXPECT_THROW(parse_frame_status("OK"), Error);
}

}  // namespace facelab
