// The mediapipe478 plugin through its exported C functions, dlopen-ed as the host loads it, with a host
// table of the test's own: registration, config and model errors, detect/predict and tracking.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "facelab/plugin/landmarks.h"
#include "support/test_support.h"
#include "test_images.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

constexpr int kPoints = 478;

// What the host records of one plugin: its registrations, the last error and the log.
struct TestHost {
  facelab_host_api api{};
  std::vector<const facelab_landmark_detector*> detectors;
  std::string error;
  std::vector<std::string> warnings;

  TestHost() {
    api.struct_size = sizeof(facelab_host_api);
    api.abi_version = FACELAB_PLUGIN_ABI_VERSION;
    api.host = this;
    api.log = [](void* host, int level, const char* message) {
      if (level >= FACELAB_LOG_WARNING) static_cast<TestHost*>(host)->warnings.push_back(message);
    };
    api.set_error = [](void* host, const char* message) { static_cast<TestHost*>(host)->error = message; };
    // The source tree's data/ folder, the last place the real host looks.
    api.find_data_file = [](void*, const char* relative, char* path, uint32_t capacity) -> int {
      const std::string found = (fs::path(FACELAB_SOURCE_DATA_DIR) / relative).string();
      if (!fs::exists(found)) return FACELAB_ERROR;
      if (found.size() + 1 > capacity) return FACELAB_TRUNCATED;
      found.copy(path, found.size());
      path[found.size()] = '\0';
      return int(found.size());
    };
    api.register_landmark_detector = [](facelab_registry* registry, const facelab_landmark_detector* detector) {
      reinterpret_cast<TestHost*>(registry)->detectors.push_back(detector);
      return int(FACELAB_OK);
    };
  }
};

class Mediapipe478Plugin : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = dlopen(MEDIAPIPE478_PLUGIN, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(library_, nullptr) << dlerror();
    auto version = reinterpret_cast<facelab_plugin_abi_version_fn>(dlsym(library_, "facelab_plugin_abi_version"));
    auto registration = reinterpret_cast<facelab_plugin_register_fn>(dlsym(library_, "facelab_plugin_register"));
    ASSERT_NE(version, nullptr);
    ASSERT_NE(registration, nullptr);
    abi_version_ = version();
    ASSERT_EQ(registration(&host_.api, reinterpret_cast<facelab_registry*>(&host_)), FACELAB_OK);
    ASSERT_EQ(host_.detectors.size(), 1u);
    detector_ = host_.detectors[0];
  }
  void TearDown() override {
    if (instance_) detector_->destroy(instance_);
    // Libraries stay loaded, as in the host (DESIGN.md §7): no dlclose.
  }

  int create(const std::string& config) { return detector_->create(&host_.api, config.c_str(), &instance_); }

  TestHost host_;
  void* library_ = nullptr;
  uint32_t abi_version_ = 0;
  const facelab_landmark_detector* detector_ = nullptr;
  void* instance_ = nullptr;
};

facelab_image view(const test::Rgb8Image& image) {
  return {uint32_t(image.width), uint32_t(image.height), uint32_t(image.width) * 3, image.rgb.data()};
}

TEST_F(Mediapipe478Plugin, RegistersOneDetectorOfTheMediapipe478LayoutWith3dPoints) {
  EXPECT_EQ(abi_version_ >> 16, FACELAB_PLUGIN_ABI_MAJOR);
  EXPECT_STREQ(detector_->name, "mediapipe478");
  EXPECT_STREQ(detector_->layout, "mediapipe478");
  EXPECT_EQ(detector_->point_count, 478u);
  EXPECT_EQ(detector_->dimensions, 3u);
  EXPECT_EQ(detector_->struct_size, sizeof(facelab_landmark_detector));
}

TEST_F(Mediapipe478Plugin, CreateNamesAMissingModelFile) {
  const std::string missing = (test::scratch_dir() / "absent.onnx").string();
  EXPECT_EQ(create(R"({"landmark_model": ")" + missing + R"("})"), FACELAB_ERROR);
  EXPECT_NE(host_.error.find(missing), std::string::npos) << host_.error;
  EXPECT_EQ(instance_, nullptr);
}

TEST_F(Mediapipe478Plugin, CreateNamesAModelFileThatIsNotOnnx) {
  const fs::path broken = test::scratch_dir() / "broken.onnx";
  std::ofstream(broken) << "this is not a protobuf";
  EXPECT_EQ(create(R"({"detector_model": ")" + broken.string() + R"("})"), FACELAB_ERROR);
  EXPECT_NE(host_.error.find(broken.string()), std::string::npos) << host_.error;
}

TEST_F(Mediapipe478Plugin, CreateRefusesAMistypedConfigValueNamingTheKey) {
  EXPECT_EQ(create(R"({"min_detection_score": "high"})"), FACELAB_BAD_ARGUMENT);
  EXPECT_NE(host_.error.find("min_detection_score"), std::string::npos) << host_.error;
}

TEST_F(Mediapipe478Plugin, CreateWarnsOfAnUnknownConfigKey) {
  ASSERT_EQ(create(R"({"plugin": "mediapipe478", "detectr_model": "x.onnx"})"), FACELAB_OK) << host_.error;
  ASSERT_EQ(host_.warnings.size(), 1u);
  EXPECT_NE(host_.warnings[0].find("detectr_model"), std::string::npos);
}

TEST_F(Mediapipe478Plugin, ModelIdGivesTheSha256OfBothModels) {
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const std::string id = detector_->model_id(instance_);
  EXPECT_NE(id.find("03c387949a054bbc9d351f90ed4a29b0ed4fab4052d325c4df4f51bc8a48cf7e"), std::string::npos) << id;
  EXPECT_NE(id.find("a9e5c486632ca90f710efa69e3447e96110fb3de0aa3096e788937d1af127ff5"), std::string::npos) << id;
}

TEST_F(Mediapipe478Plugin, DetectReportsTruncationWhenTheArrayIsTooSmall) {
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const test::Rgb8Image image = test::shared_image("astronaut.png");
  const facelab_image frame = view(image);
  EXPECT_EQ(detector_->detect(instance_, &frame, nullptr, 0), FACELAB_TRUNCATED);
}

TEST_F(Mediapipe478Plugin, PredictsTheDetectedFaceWithPresenceAsEveryPointsConfidence) {
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const test::Rgb8Image image = test::shared_image("obama.jpg");
  const facelab_image frame = view(image);
  facelab_box boxes[4];
  ASSERT_EQ(detector_->detect(instance_, &frame, boxes, 4), 1) << host_.error;
  std::vector<float> points(kPoints * 3), confidence(kPoints);
  float presence = 0;
  ASSERT_EQ(detector_->predict(instance_, &frame, &boxes[0], nullptr, points.data(), confidence.data(), &presence),
            FACELAB_OK)
      << host_.error;
  EXPECT_GT(presence, 0.99f);
  for (float c : confidence) ASSERT_EQ(c, presence);
  const test::ReferenceFace reference = test::reference_face("obama.jpg");
  for (const auto& [index, uv] : reference.points) {
    EXPECT_NEAR(points[3 * index], uv[0], 1.0f) << "point " << index;
    EXPECT_NEAR(points[3 * index + 1], uv[1], 1.0f) << "point " << index;
  }
}

TEST_F(Mediapipe478Plugin, PredictsFromABoxItDidNotDetect) {
  // A box from elsewhere (a shot's hint, another detector): the plugin finds the face around it to level
  // the crop, and lands within 2 px of the reference on this 94 px face.
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const test::Rgb8Image image = test::shared_image("astronaut.png");
  const facelab_image frame = view(image);
  const facelab_box hint{170, 75, 280, 185, 1};
  std::vector<float> points(kPoints * 3), confidence(kPoints);
  ASSERT_EQ(detector_->predict(instance_, &frame, &hint, nullptr, points.data(), confidence.data(), nullptr), FACELAB_OK)
      << host_.error;
  for (const auto& [index, uv] : test::reference_face("astronaut.png").points) {
    EXPECT_NEAR(points[3 * index], uv[0], 2.0f) << "point " << index;
    EXPECT_NEAR(points[3 * index + 1], uv[1], 2.0f) << "point " << index;
  }
}

TEST_F(Mediapipe478Plugin, TrackingFromThePreviousPointsGivesNearlyTheDetectModePoints) {
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const test::Rgb8Image image = test::shared_image("astronaut.png");
  const facelab_image frame = view(image);
  facelab_box box;
  ASSERT_EQ(detector_->detect(instance_, &frame, &box, 1), 1) << host_.error;
  std::vector<float> detected(kPoints * 3), tracked(kPoints * 3), confidence(kPoints);
  ASSERT_EQ(detector_->predict(instance_, &frame, &box, nullptr, detected.data(), confidence.data(), nullptr), FACELAB_OK);
  float presence = 0;
  ASSERT_EQ(detector_->predict(instance_, &frame, nullptr, detected.data(), tracked.data(), confidence.data(), &presence),
            FACELAB_OK)
      << host_.error;
  EXPECT_GT(presence, 0.99f);
  double sum = 0;
  for (int i = 0; i < kPoints; ++i) sum += std::hypot(tracked[3 * i] - detected[3 * i], tracked[3 * i + 1] - detected[3 * i + 1]);
  EXPECT_LT(sum / kPoints, 1.0);  // measured 0.50 px on this 94 px face
}

TEST_F(Mediapipe478Plugin, PredictRefusesPreviousPointsThatAreNotFinite) {
  ASSERT_EQ(create("{}"), FACELAB_OK) << host_.error;
  const test::Rgb8Image image = test::shared_image("astronaut.png");
  const facelab_image frame = view(image);
  std::vector<float> previous(kPoints * 3, NAN), points(kPoints * 3), confidence(kPoints);
  EXPECT_EQ(detector_->predict(instance_, &frame, nullptr, previous.data(), points.data(), confidence.data(), nullptr),
            FACELAB_BAD_ARGUMENT);
}

}  // namespace
}  // namespace facelab
