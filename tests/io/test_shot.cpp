#include "facelab/shot.h"

#include <gtest/gtest.h>

#include <functional>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

constexpr int kPlateWidth = 16, kPlateHeight = 12;


// A shot folder: plates/plate.0001-0005.png (16×12), rigs/face/rig.json, and shot.json naming them.
struct ShotFixture {
  fs::path dir = test::scratch_dir();
  json::Value doc;

  ShotFixture() {
    Image image;
    image.width = kPlateWidth;
    image.height = kPlateHeight;
    image.rgb.assign(kPlateWidth * kPlateHeight * 3, 0.25f);
    for (int n = 1; n <= 5; ++n) write_image(dir / "plates" / ("plate.000" + std::to_string(n) + ".png"), image);
    write_file_atomic(dir / "rigs" / "face" / "rig.json", "{}");
    doc = json::parse_text(R"({
      "format": "facelab.shot/1", "name": "fixture",
      "plates": { "path": "plates/plate.####.png", "first_frame": 1, "frames": [2, 4], "colorspace": "srgb",
                  "fps": [30000, 1001] },
      "camera": { "model": "pinhole", "width": 16, "height": 12, "fov_y_deg": 40 },
      "actors": [ { "name": "actor1", "rig": "rigs/face/rig.json", "identity": "unknown",
                    "hint": { "frame": 3, "box": [2, 1, 12, 10] },
                    "landmarks": { "plugin": "mediapipe478", "min_presence": 0.5 } } ],
      "solve": { "keyframes": 2 } })", "fixture");
  }

  fs::path write() const {
    write_file_atomic(dir / "shot.json", json::dump(doc));
    return dir / "shot.json";
  }

  Error error_reading() const {
    const fs::path path = write();
    Error e = test::capture_error([&] { read_shot(path); });
    EXPECT_EQ(e.file_path(), path.string()) << e.what();
    return e;
  }
};

}  // namespace

TEST(ShotFile, ReadsEverySection) {
  const Shot shot = read_shot(ShotFixture().write());
  EXPECT_EQ(shot.name, "fixture");
  EXPECT_EQ(shot.frames, (std::array<int, 2>{2, 4}));
  EXPECT_EQ(shot.fps, (std::array<long, 2>{30000, 1001}));
  EXPECT_EQ(shot.plates.colour_space, ColourSpace::kSrgb);
  EXPECT_DOUBLE_EQ(shot.camera.fy, Intrinsics::from_fov_y(40.0, 16, 12).fy);
  ASSERT_EQ(shot.actors.size(), 1u);
  EXPECT_EQ(shot.actors[0].landmark_plugin, "mediapipe478");
  EXPECT_EQ(shot.actors[0].landmarks_config["min_presence"], 0.5);
  EXPECT_EQ(shot.actors[0].hint->box, (std::array<double, 4>{2, 1, 12, 10}));
  EXPECT_EQ(shot.solve["keyframes"], 2);
}

TEST(ShotFile, PathsResolveAgainstTheShotFilesFolder) {
  const ShotFixture fixture;
  const Shot shot = read_shot(fixture.write());
  EXPECT_EQ(shot.plates.path, (fixture.dir / "plates" / "plate.####.png").lexically_normal());
  EXPECT_EQ(shot.actors[0].rig, (fixture.dir / "rigs" / "face" / "rig.json").lexically_normal());
  EXPECT_TRUE(shot.file.is_absolute());
}

TEST(ShotFile, WriteThenReadGivesTheSameShot) {
  ShotFixture fixture;
  fixture.doc["camera"]["distortion"] = {{"model", "opencv_radial"}, {"k1", -0.1}, {"k2", 0.01}};
  const Shot in = read_shot(fixture.write());
  // Another folder, so that every relative path has to be rewritten.
  const fs::path copy = fixture.dir / "versions" / "v2" / "shot.json";
  write_shot(copy, in);
  const Shot out = read_shot(copy);

  EXPECT_EQ(out.name, in.name);
  EXPECT_EQ(out.plates.path, in.plates.path);
  EXPECT_EQ(out.plates.first_frame, in.plates.first_frame);
  EXPECT_EQ(out.plates.colour_space, in.plates.colour_space);
  EXPECT_EQ(out.frames, in.frames);
  EXPECT_EQ(out.fps, in.fps);
  EXPECT_EQ(out.camera.fx, in.camera.fx);
  EXPECT_EQ(out.camera.fy, in.camera.fy);
  EXPECT_EQ(out.camera.cx, in.camera.cx);
  EXPECT_EQ(out.camera.cy, in.camera.cy);
  EXPECT_EQ(out.camera.width, in.camera.width);
  EXPECT_EQ(out.camera.height, in.camera.height);
  ASSERT_TRUE(out.camera.distortion.has_value());
  EXPECT_EQ(out.camera.distortion->k1, -0.1);
  EXPECT_EQ(out.camera.distortion->k2, 0.01);
  ASSERT_EQ(out.actors.size(), 1u);
  EXPECT_EQ(out.actors[0].name, in.actors[0].name);
  EXPECT_EQ(out.actors[0].rig, in.actors[0].rig);
  EXPECT_EQ(out.actors[0].identity, in.actors[0].identity);
  EXPECT_EQ(out.actors[0].hint->frame, in.actors[0].hint->frame);
  EXPECT_EQ(out.actors[0].hint->box, in.actors[0].hint->box);
  EXPECT_EQ(out.actors[0].landmark_plugin, in.actors[0].landmark_plugin);
  EXPECT_EQ(out.actors[0].landmarks_config, in.actors[0].landmarks_config);
  EXPECT_EQ(out.actors[0].specular, in.actors[0].specular);
  EXPECT_EQ(out.solve, in.solve);
}

TEST(ShotFile, WrittenPathsAreRelativeToTheNewFile) {
  const ShotFixture fixture;
  const Shot shot = read_shot(fixture.write());
  const fs::path copy = fixture.dir / "versions" / "shot.json";
  write_shot(copy, shot);
  const json::Value doc = json::parse_file(copy);
  EXPECT_EQ(doc["plates"]["path"], "../plates/plate.####.png");
  EXPECT_EQ(doc["actors"][0]["rig"], "../rigs/face/rig.json");
}

TEST(ShotFile, BadJsonIsAParseErrorNamingTheFile) {
  const fs::path path = test::scratch_dir() / "shot.json";
  write_file_atomic(path, "{ \"format\": \"facelab.shot/1\", ");
  const Error e = test::capture_error([&] { read_shot(path); });
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(e.file_path(), path.string());
}

TEST(ShotFile, MissingKeyNamesIt) {
  ShotFixture fixture;
  fixture.doc["camera"].erase("height");
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "camera.height");
}

TEST(ShotFile, WrongTypeNamesTheKey) {
  ShotFixture fixture;
  fixture.doc["plates"]["first_frame"] = "one";
  EXPECT_EQ(fixture.error_reading().key_name(), "plates.first_frame");
}

TEST(ShotFile, InvertedFrameRangeNamesTheKey) {
  ShotFixture fixture;
  fixture.doc["plates"]["frames"] = {4, 2};
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.key_name(), "plates.frames");
  EXPECT_NE(e.message().find("inverted"), std::string::npos);
}

TEST(ShotFile, FrameRangeBeyondThePlateNamesTheKey) {
  ShotFixture fixture;
  fixture.doc["plates"]["frames"] = {2, 6};
  EXPECT_EQ(fixture.error_reading().key_name(), "plates.frames");
}

TEST(ShotFile, WithoutPlateCheckTheRangeIsNotComparedWithThePlate) {
  ShotFixture fixture;
  fixture.doc["plates"]["frames"] = {2, 6};
  EXPECT_EQ(read_shot(fixture.write(), false).frames[1], 6);
}

TEST(ShotFile, MissingFramesDefaultToTheWholePlate) {
  ShotFixture fixture;
  fixture.doc["plates"].erase("frames");
  EXPECT_EQ(read_shot(fixture.write()).frames, (std::array<int, 2>{1, 5}));
}

TEST(ShotFile, MissingPlatesNameThePlatesPathKey) {
  ShotFixture fixture;
  fixture.doc["plates"]["path"] = "elsewhere/plate.####.png";
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(e.key_name(), "plates.path");
  EXPECT_NE(e.message().find("elsewhere"), std::string::npos);
}

TEST(ShotFile, PlateFrameOfAnotherSizeNamesThePlatesPathKeyAndTheFrame) {
  ShotFixture fixture;
  Image small;
  small.width = 8;
  small.height = 6;
  small.rgb.assign(8 * 6 * 3, 0.5f);
  write_image(fixture.dir / "plates" / "plate.0004.png", small);
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.key_name(), "plates.path");
  EXPECT_EQ(e.frame_number(), 4);
}

TEST(ShotFile, MatteOfAnotherSizeNamesTheMatteKey) {
  ShotFixture fixture;
  Image matte;
  matte.width = 8;
  matte.height = 6;
  matte.rgb.assign(8 * 6 * 3, 1.0f);
  write_image(fixture.dir / "matte" / "matte.0001.png", matte);
  fixture.doc["plates"]["matte"] = "matte/matte.####.png";
  EXPECT_EQ(fixture.error_reading().key_name(), "plates.matte");
}

TEST(ShotFile, MissingRigNamesTheActorsRigKey) {
  ShotFixture fixture;
  fixture.doc["actors"][0]["rig"] = "rigs/nobody/rig.json";
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(e.key_name(), "actors[0].rig");
}

TEST(ShotFile, DuplicateActorNamesNameTheSecond) {
  ShotFixture fixture;
  fixture.doc["actors"].push_back(fixture.doc["actors"][0]);
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "actors[1].name");
}

TEST(ShotFile, HintFrameOutsideTheRangeNamesTheKey) {
  ShotFixture fixture;
  fixture.doc["actors"][0]["hint"]["frame"] = 5;
  EXPECT_EQ(fixture.error_reading().key_name(), "actors[0].hint.frame");
}

TEST(ShotFile, AnActorWithoutASpecularScaleHasSkinsLobe) {
  ShotFixture fixture;
  EXPECT_EQ(read_shot(fixture.write()).actors[0].specular, 1.0);
  fixture.doc["actors"][0]["specular"] = 0.0;
  EXPECT_EQ(read_shot(fixture.write()).actors[0].specular, 0.0);
}

TEST(ShotFile, ANegativeSpecularScaleNamesTheKey) {
  ShotFixture fixture;
  fixture.doc["actors"][0]["specular"] = -0.5;
  EXPECT_EQ(fixture.error_reading().key_name(), "actors[0].specular");
}

TEST(ShotFile, HintBoxWithX1NotAfterX0NamesTheKey) {
  ShotFixture fixture;
  fixture.doc["actors"][0]["hint"]["box"] = {12, 1, 12, 10};
  EXPECT_EQ(fixture.error_reading().key_name(), "actors[0].hint.box");
}

TEST(ShotFile, CameraOfAnotherAspectThanThePlateNamesTheCameraSize) {
  ShotFixture fixture;
  fixture.doc["camera"]["width"] = 20;
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "camera.width");
}

TEST(ShotFile, ProportionalProxyPlateScalesTheIntrinsics) {
  ShotFixture fixture;
  fixture.doc["camera"] = {{"width", 32}, {"height", 24}, {"fx", 40.0}, {"fy", 44.0}, {"cx", 16.5}, {"cy", 12.0}};
  const Shot shot = read_shot(fixture.write());
  EXPECT_EQ(shot.camera.width, kPlateWidth);
  EXPECT_EQ(shot.camera.height, kPlateHeight);
  EXPECT_DOUBLE_EQ(shot.camera.fx, 20.0);
  EXPECT_DOUBLE_EQ(shot.camera.fy, 22.0);
  EXPECT_DOUBLE_EQ(shot.camera.cx, 8.25);
  EXPECT_DOUBLE_EQ(shot.camera.cy, 6.0);
}

TEST(ShotFile, FovAndFocalLengthTogetherAreAmbiguous) {
  ShotFixture fixture;
  fixture.doc["camera"]["fx"] = 20.0;
  EXPECT_EQ(fixture.error_reading().key_name(), "camera.fov_y_deg");
}

TEST(ShotFile, UnknownColourSpaceNamesTheKeyAndSaysOcioIsNotSupported) {
  ShotFixture fixture;
  fixture.doc["plates"]["colorspace"] = "ARRI LogC";
  const Error e = fixture.error_reading();
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "plates.colorspace");
  EXPECT_NE(e.message().find("OpenColorIO"), std::string::npos);
}

TEST(ShotFile, FractionalFpsIsKeptInThousandths) {
  ShotFixture fixture;
  fixture.doc["plates"]["fps"] = 29.97;
  EXPECT_EQ(read_shot(fixture.write()).fps, (std::array<long, 2>{29970, 1000}));
}

TEST(ShotFile, PerFrameCameraModelIsNotSupported) {
  ShotFixture fixture;
  fixture.doc["camera"]["model"] = "matchmove";
  EXPECT_EQ(fixture.error_reading().key_name(), "camera.model");
}

TEST(ShotFile, UnknownKeyIsAWarningNamingIt) {
  ShotFixture fixture;
  fixture.doc["plates"]["colour"] = "srgb";
  const fs::path path = fixture.write();
  testing::internal::CaptureStderr();
  read_shot(path);
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("plates.colour"), std::string::npos) << log;
}

TEST(ShotFile, UnknownActorNameIsAUsageErrorNamingTheShot) {
  const fs::path path = ShotFixture().write();
  const Shot shot = read_shot(path);
  EXPECT_EQ(shot.actor("actor1").name, "actor1");
  const Error e = test::capture_error([&] { shot.actor("actor2"); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_EQ(fs::path(e.file_path()), shot.file);
}

}  // namespace facelab
