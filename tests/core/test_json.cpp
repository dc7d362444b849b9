#include "facelab/json.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace facelab::json {
namespace {


const Value kDoc = parse_text(R"({"camera": {"width": 176, "fx": 1.5, "name": "cam", "frames": [1, "x"]},
                                  "flag": true})", "shot.json");

}  // namespace

TEST(JsonObject, ReadsTypedValues) {
  const Object root(kDoc, "shot.json");
  const Object camera = root.object("camera");
  EXPECT_EQ(camera.get<int>("width"), 176);
  EXPECT_DOUBLE_EQ(camera.get<double>("fx"), 1.5);
  EXPECT_DOUBLE_EQ(camera.get<double>("width"), 176.0);
  EXPECT_EQ(camera.get<std::string>("name"), "cam");
  EXPECT_TRUE(root.get<bool>("flag"));
  EXPECT_EQ(camera.get_or<int>("height", 144), 144);
  EXPECT_FALSE(camera.get_optional<double>("fy").has_value());
}

TEST(JsonObject, MissingKeyNamesFileAndDottedKey) {
  const Error e = test::capture_error([] { Object(kDoc, "shot.json").object("camera").get<double>("fy"); });
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), "shot.json");
  EXPECT_EQ(e.key_name(), "camera.fy");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
}

TEST(JsonObject, WrongTypeNamesTheKey) {
  const Error e = test::capture_error([] { Object(kDoc, "shot.json").object("camera").get<int>("name"); });
  EXPECT_EQ(e.key_name(), "camera.name");
  EXPECT_NE(std::string(e.what()).find("expected an integer"), std::string::npos);
}

TEST(JsonObject, WrongArrayElementNamesItsIndex) {
  const Error e = test::capture_error(
      [] { Object(kDoc, "shot.json").object("camera").get<std::vector<int>>("frames"); });
  EXPECT_EQ(e.key_name(), "camera.frames[1]");
}

TEST(JsonObject, FractionalNumberIsNotAnInteger) {
  const Error e = test::capture_error([] { Object(kDoc, "shot.json").object("camera").get<int>("fx"); });
  EXPECT_EQ(e.key_name(), "camera.fx");
}

TEST(JsonParse, SyntaxErrorNamesTheFile) {
  const Error e = test::capture_error([] { parse_text("{\"a\": }", "broken.json"); });
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.file_path(), "broken.json");
}

TEST(JsonFormat, AcceptsItsOwnMajorAndRefusesOthers) {
  expect_format(parse_text(R"({"format": "facelab.shot/1"})", "a"), "a", "facelab.shot", 1);
  const Error other = test::capture_error([] {
    expect_format(parse_text(R"({"format": "facelab.shot/2"})", "a"), "a", "facelab.shot", 1);
  });
  EXPECT_NE(std::string(other.what()).find("not supported"), std::string::npos);
  const Error wrong = test::capture_error([] {
    expect_format(parse_text(R"({"format": "facelab.rig/1"})", "a"), "a", "facelab.shot", 1);
  });
  EXPECT_EQ(wrong.key_name(), "format");
}

TEST(JsonDump, DoublesRoundTrip) {
  const double x = 0.1 + 0.2;
  const Value v = parse_text(dump(Value{{"x", x}}), "round");
  EXPECT_EQ(v["x"].get<double>(), x);
}

}  // namespace facelab::json
