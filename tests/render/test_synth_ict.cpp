// Synthetic shots on the ICT rig: what synth writes reads back, re-rendering the ground truth with the
// same pipeline reproduces the plates before noise (the round trip, ≤ 1e-4 in float32 EXR), also with the
// key's cast shadows (key_shadows), and a profile stays framed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

#include "facelab/compute.h"
#include "facelab/plates.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {

PlateSource sequence(const std::filesystem::path& pattern) {
  PlateSource source;
  source.path = pattern;
  return source;
}

// One small synthetic shot, rendered by the first test of the process (ctest runs one test per process;
// by hand, the suite shares it).
class SyntheticShot : public ::testing::Test {
 protected:
  void SetUp() override {
    if (result_) return;
    context_ = std::make_unique<compute::Context>();
    SynthOptions options;
    options.rig = test::ict_rig_path();
    options.out = test::scratch_dir() / "synthetic";
    options.frames = 3;
    options.width = 160;
    options.height = 120;
    options.seed = 11;
    options.keep_clean = true;
    result_ = std::make_unique<SynthResult>(synthesise_shot(*context_, options));
  }
  static void TearDownTestSuite() {
    result_.reset();
    context_.reset();
  }

  static std::unique_ptr<compute::Context> context_;
  static std::unique_ptr<SynthResult> result_;
};

std::unique_ptr<compute::Context> SyntheticShot::context_;
std::unique_ptr<SynthResult> SyntheticShot::result_;

TEST_F(SyntheticShot, ShotDescribesTheLinearPlatesCameraAndActor) {
  const Shot shot = read_shot(result_->shot);
  EXPECT_EQ(shot.frames, (std::array<int, 2>{1, 3}));
  ASSERT_TRUE(shot.plates.colour_space.has_value());
  EXPECT_EQ(*shot.plates.colour_space, ColourSpace::kLinear);
  EXPECT_EQ(shot.camera.width, 160);
  EXPECT_EQ(shot.camera.height, 120);
  ASSERT_EQ(shot.actors.size(), 1u);
  EXPECT_EQ(shot.actors[0].identity, "unknown");
  EXPECT_EQ(std::filesystem::canonical(shot.actors[0].rig), std::filesystem::canonical(test::ict_rig_path()));
  ASSERT_TRUE(shot.actors[0].hint.has_value());
  const auto& box = shot.actors[0].hint->box;
  EXPECT_EQ(shot.actors[0].hint->frame, 1);
  EXPECT_LT(box[0], box[2]);
  EXPECT_LT(box[1], box[3]);
  EXPECT_GT((box[3] - box[1]) / 120.0, 0.3) << "the face should fill a good part of the plate";
}

TEST_F(SyntheticShot, GroundTruthHasAnOkPoseAndWeightsForEveryFrame) {
  const Solution gt = read_solution(result_->ground_truth);
  const Rig rig = load_rig(test::ict_rig_path());
  ASSERT_EQ(gt.actors.size(), 1u);
  const SolvedActor& actor = gt.actors[0];
  EXPECT_EQ(actor.expressions, rig.expression_names);
  EXPECT_EQ(actor.identity.size(), static_cast<std::size_t>(rig.identity_count()));
  EXPECT_EQ(actor.rig_hash, rig.content_hash);
  ASSERT_TRUE(actor.light.has_value());
  ASSERT_EQ(actor.frames.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(actor.frames[i].frame, i + 1);
    EXPECT_EQ(actor.frames[i].status, FrameStatus::kOk);
    EXPECT_TRUE(actor.frames[i].pose.has_value());
    EXPECT_EQ(actor.frames[i].weights.size(), actor.expressions.size());
  }
}

TEST_F(SyntheticShot, GroundTruthHasNoKeyLightWithoutKeyShadows) {
  const Solution gt = read_solution(result_->ground_truth);
  const SolvedActor& actor = gt.actors.at(0);
  EXPECT_FALSE(actor.key.has_value());
  for (const SolvedFrame& frame : actor.frames) EXPECT_FALSE(frame.key.has_value()) << "frame " << frame.frame;
}

TEST_F(SyntheticShot, ReRenderingTheGroundTruthGivesTheCleanPlates) {
  const Shot shot = read_shot(result_->shot);
  const Solution gt = read_solution(result_->ground_truth);
  const SolvedActor& actor = gt.actors[0];
  const Rig rig = load_rig(shot.actors[0].rig);
  const std::vector<float> albedo = read_vertex_albedo(result_->ground_truth.parent_path() / actor.albedo, rig.vertex_count);
  ShLight light{};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) light[k][c] = static_cast<float>((*actor.light)[k][c]);
  RigRenderer renderer(*context_, rig, static_cast<int>(actor.identity.size()), albedo);

  Plates clean(sequence(result_->clean_plates));
  ASSERT_EQ(clean.frame_count(), 3);
  for (const SolvedFrame& frame : actor.frames) {
    RigCoefficients coefficients;
    coefficients.expressions.assign(frame.weights.begin(), frame.weights.end());
    coefficients.identity.assign(actor.identity.begin(), actor.identity.end());
    renderer.render(coefficients, *frame.pose, shot.camera, light, static_cast<float>(actor.specular));
    Image plate = synthetic_background(shot.camera.width, shot.camera.height);
    composite(renderer.shaded(), plate);

    const Image& expected = clean.frame(frame.frame);
    ASSERT_EQ(expected.rgb.size(), plate.rgb.size());
    double worst = 0;
    for (std::size_t i = 0; i < plate.rgb.size(); ++i) worst = std::max(worst, double(std::abs(plate.rgb[i] - expected.rgb[i])));
    EXPECT_LE(worst, 1e-4) << "frame " << frame.frame;
    long covered = 0;
    for (float m : renderer.shaded().mask) covered += m > 0;
    EXPECT_GT(covered, 160 * 120 / 10) << "frame " << frame.frame << ": the head should cover the plate";
  }
}

TEST_F(SyntheticShot, PlatesCarryTheSensorNoise) {
  Plates noisy(sequence(result_->plates));
  Plates clean(sequence(result_->clean_plates));
  const Image& a = noisy.frame(2);
  const Image& b = clean.frame(2);
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = a.rgb[i] - b.rgb[i];
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(a.rgb.size());
  EXPECT_NEAR(sum / n, 0.0, 5e-4);
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), SynthOptions{}.noise_sigma, 2e-4);
}

// A one-frame shot of the neutral with key_shadows: small, as only the light it writes and one re-render are
// checked. Rendered by the first test of the process, as SyntheticShot.
class SyntheticKeyShadows : public ::testing::Test {
 protected:
  void SetUp() override {
    if (result_) return;
    context_ = std::make_unique<compute::Context>();
    options_.rig = test::ict_rig_path();
    options_.out = test::scratch_dir() / "synthetic_key";
    options_.frames = 1;
    options_.width = 120;
    options_.height = 90;
    options_.seed = 5;
    options_.identity_modes = 0;
    options_.keep_clean = true;
    options_.key_shadows = true;
    result_ = std::make_unique<SynthResult>(synthesise_shot(*context_, options_));
  }
  static void TearDownTestSuite() {
    result_.reset();
    context_.reset();
  }

  static SynthOptions options_;
  static std::unique_ptr<compute::Context> context_;
  static std::unique_ptr<SynthResult> result_;
};

SynthOptions SyntheticKeyShadows::options_;
std::unique_ptr<compute::Context> SyntheticKeyShadows::context_;
std::unique_ptr<SynthResult> SyntheticKeyShadows::result_;

TEST_F(SyntheticKeyShadows, GroundTruthHoldsTheKeyBesideTheFillLight) {
  const Solution gt = read_solution(result_->ground_truth);
  const SolvedActor& actor = gt.actors.at(0);
  const KeyAndFillLight expected = key_and_fill_light(options_.seed);
  ASSERT_TRUE(actor.key.has_value());
  for (int c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(actor.key->direction[c], expected.key.direction[c]) << c;
    EXPECT_EQ(actor.key->radiance[c], expected.key.radiance[c]) << c;
  }
  ASSERT_TRUE(actor.light.has_value());
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(float((*actor.light)[k][c]), expected.fill[k][c]) << "row " << k;
  EXPECT_FALSE(actor.frames.at(0).key.has_value()) << "the key is the actor's, shared by the frames";
}

TEST_F(SyntheticKeyShadows, ReRenderingTheGroundTruthsKeyGivesTheCleanPlate) {
  const Shot shot = read_shot(result_->shot);
  const Solution gt = read_solution(result_->ground_truth);
  const SolvedActor& actor = gt.actors.at(0);
  const Rig rig = load_rig(shot.actors[0].rig);
  const std::vector<float> albedo = read_vertex_albedo(result_->ground_truth.parent_path() / actor.albedo, rig.vertex_count);
  ShLight light{};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) light[k][c] = static_cast<float>((*actor.light)[k][c]);
  RigRenderer renderer(*context_, rig, 0, albedo);
  const SolvedFrame& frame = actor.frames.at(0);
  RigCoefficients coefficients;
  coefficients.expressions.assign(frame.weights.begin(), frame.weights.end());
  renderer.render(coefficients, *frame.pose, shot.camera, light, static_cast<float>(actor.specular), *actor.key);
  Image plate = synthetic_background(shot.camera.width, shot.camera.height);
  composite(renderer.shaded(), plate);
  Plates clean(sequence(result_->clean_plates));
  const Image& expected = clean.frame(1);
  ASSERT_EQ(expected.rgb.size(), plate.rgb.size());
  double worst = 0;
  for (std::size_t i = 0; i < plate.rgb.size(); ++i) worst = std::max(worst, double(std::abs(plate.rgb[i] - expected.rgb[i])));
  EXPECT_LE(worst, 1e-4);
  long covered = 0, shadowed = 0;
  for (std::size_t p = 0; p < renderer.key_visibility().size(); ++p) {
    if (renderer.shaded().mask[p] == 0.0f) continue;
    ++covered;
    shadowed += renderer.key_visibility()[p] == 0.0f;
  }
  std::printf("%ld of %ld face pixels in the key's shadow\n", shadowed, covered);
  EXPECT_GT(shadowed, 0) << "the key should cast shadows";
}

// The box of the neutral's projected iBUG-68 landmarks, seen with `pose`: {x0, y0, x1, y1}.
std::array<double, 4> landmark_box(const Rig& rig, const Intrinsics& camera, const Pose& pose) {
  std::array<double, 4> box{1e30, 1e30, -1e30, -1e30};
  for (int v : rig.landmarks.at("ibug68")) {
    const Vec3 x{rig.neutral[3 * v], rig.neutral[3 * v + 1], rig.neutral[3 * v + 2]};
    const auto uv = project(camera, pose.to_camera(x));
    box = {std::min(box[0], uv[0]), std::min(box[1], uv[1]), std::max(box[2], uv[0]), std::max(box[3], uv[1])};
  }
  return box;
}

// Turned about the rig's origin, 8 cm behind the landmarks' centre, a 60° profile's landmarks would sit
// about 80 px (of 640) left of where they are framed. Measured: box centre 343 px across, 238 px down.
TEST(SyntheticFraming, KeepsAProfileCentredOnThePlate) {
  const Rig rig = load_rig(test::ict_rig_path());
  const Intrinsics camera = Intrinsics::from_fov_y(30.0, 640, 480);
  const double yaw = 60.0 * 3.14159265358979323846 / 180.0;
  const Pose frontal{{0, 0, 0}, framing_translation(rig, camera, 0.35)};
  const Pose profile{{0, yaw, 0}, framing_translation(rig, camera, 0.35, 60.0)};
  const std::array<double, 4> a = landmark_box(rig, camera, frontal), b = landmark_box(rig, camera, profile);
  std::printf("frontal box [%.1f %.1f %.1f %.1f], 60 deg profile box [%.1f %.1f %.1f %.1f]\n", a[0], a[1], a[2],
              a[3], b[0], b[1], b[2], b[3]);
  EXPECT_NEAR(0.5 * (b[0] + b[2]), 320.0, 0.05 * 640) << "across";
  EXPECT_NEAR(0.5 * (b[1] + b[3]), 240.0, 0.05 * 480) << "up and down";
  EXPECT_NEAR(b[3] - b[1], a[3] - a[1], 0.1 * (a[3] - a[1])) << "the profile keeps the face's height";
}

}  // namespace
}  // namespace facelab
