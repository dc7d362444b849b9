// The pieces of synthetic shots that need no rig: the per-vertex albedo file, the background, the noise
// and the SH lights; the options synth refuses.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/rig_render.h"
#include "facelab/synth.h"
#include "shared/sh.h"
#include "support/test_support.h"

namespace facelab {
namespace {

std::vector<float> ramp(int vertices) {
  std::vector<float> albedo(std::size_t(vertices) * 3);
  for (std::size_t i = 0; i < albedo.size(); ++i) albedo[i] = 0.001f * static_cast<float>(i) + 1e-7f;
  return albedo;
}

TEST(VertexAlbedo, RoundTripsExactlyThroughTheExr) {
  const auto path = test::scratch_dir() / "actor.albedo.exr";
  const std::vector<float> albedo = ramp(300);  // two rows of 256, the second partly used
  write_vertex_albedo(path, albedo);
  EXPECT_EQ(read_vertex_albedo(path, 300), albedo);
}

TEST(VertexAlbedo, RefusesAnotherVertexCount) {
  const auto path = test::scratch_dir() / "actor.albedo.exr";
  write_vertex_albedo(path, ramp(300));
  const Error e = test::capture_error([&] { read_vertex_albedo(path, 301); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.file_path(), path.string());
}

TEST(VertexAlbedo, RefusesAnImageThatIsNotOne) {
  const auto path = test::scratch_dir() / "plate.exr";
  Image image;
  image.width = 256;
  image.height = 2;
  image.rgb.assign(256 * 2 * 3, 0.5f);
  write_image(path, image);
  EXPECT_EQ(test::capture_error([&] { read_vertex_albedo(path, 300); }).kind(), ErrorKind::kFormat);
}

TEST(SyntheticBackground, IsASmoothGradientDarkerAtTheBottom) {
  const Image b = synthetic_background(64, 48);
  EXPECT_GT(b.pixel(32, 0)[1], b.pixel(32, 47)[1]);
  for (int y = 1; y < 48; ++y) EXPECT_LT(std::abs(b.pixel(32, y)[1] - b.pixel(32, y - 1)[1]), 0.01f);
}

TEST(SensorNoise, IsDeterministicPerSeedAndFrame) {
  Image a = synthetic_background(32, 32), b = a, c = a;
  add_sensor_noise(a, 0.01, 5, 1);
  add_sensor_noise(b, 0.01, 5, 1);
  add_sensor_noise(c, 0.01, 5, 2);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_NE(a.rgb, c.rgb);
}

TEST(DirectionalLight, ShadesASurfaceFacingItByItsStrengthUpToTheBandTwoTruncation) {
  // Facing the light, s·Σ_l Â_l (2l + 1)/(4π) = s·(1/4 + 1/2 + 5/16): band 2 overshoots the cosine's peak by
  // 1/16.
  const ShLight light = directional_light({0, 0, -1}, 0.8f, {1, 1, 1});
  const float n[3] = {0, 0, -1};
  float y[9] = {0.282095f, 0.488603f * n[1], 0.488603f * n[2], 0.488603f * n[0], 0, 0,
                0.315392f * (3 * n[2] * n[2] - 1), 0, 0};
  float shade = 0;
  for (int k = 0; k < 9; ++k) shade += light[k][0] * y[k];
  EXPECT_NEAR(shade, 0.8f * 1.0625f, 1e-4f);
}

std::array<float, 3> shade(const ShLight& light, std::array<float, 3> n) {
  const float length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (float& c : n) c /= length;
  std::array<float, 3> rgb;
  fl_sh_irradiance(light[0].data(), n.data(), rgb.data());
  return rgb;
}

// Camera space, facing the camera (−z): surfaces turned 45° to the left and right of the image and a little
// up, as the two cheeks are. The key's side varies with the seed, so the brighter side is found first; the
// key is the warm light (tint 1, 0.94, 0.86) and the fill the cool one, which tells the key's side from the
// fill's whatever their strengths. Over these seeds the brighter side has at least 1.35× the other's green.
TEST(KeyFillLight, IsBrighterOnTheKeySideAndDeterministic) {
  for (std::uint64_t seed = 1; seed <= 16; ++seed) {
    const ShLight light = key_fill_light(seed);
    const std::array<float, 3> left = shade(light, {-1.0f, -0.3f, -1.0f}), right = shade(light, {1.0f, -0.3f, -1.0f});
    const std::array<float, 3>& bright = left[1] > right[1] ? left : right;
    const std::array<float, 3>& dim = left[1] > right[1] ? right : left;
    EXPECT_GT(bright[1], 1.2f * dim[1]) << "seed " << seed << ": one side is the key's";
    EXPECT_GT(bright[0] / bright[2], dim[0] / dim[2]) << "seed " << seed << ": the brighter side is the warm key's";
    EXPECT_GT(shade(light, {0, -0.5f, -1})[1], shade(light, {0, 0.5f, -1})[1]) << "seed " << seed << ": from above";
  }
  EXPECT_EQ(key_fill_light(3), key_fill_light(3));
  EXPECT_NE(key_fill_light(4), key_fill_light(3));
}

// The split of --key-shadows keeps the light: the key folded back into the SH light by directional_light gives
// key_fill_light's coefficients (up to the key direction's float normalisation), so an unshadowed surface is lit
// the same in SH bands 0–2.
TEST(KeyAndFillLight, ItsKeyFoldedBackIntoTheFillIsKeyFillLight) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const KeyAndFillLight split = key_and_fill_light(seed);
    ShLight folded = directional_light(split.key.direction, 1.0f, split.key.radiance);
    const ShLight expected = key_fill_light(seed);
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(folded[k][c] + split.fill[k][c], expected[k][c], 1e-6f) << "seed " << seed << " row " << k;
    EXPECT_LT(split.key.direction[1], 0.0f) << "seed " << seed << ": the key is from above";
    EXPECT_LT(split.key.direction[2], 0.0f) << "seed " << seed << ": the key is on the camera's side";
  }
}

TEST(SynthOptions, RefuseAHeadYawOfNinetyDegreesOrMore) {
  compute::Context context;
  SynthOptions options;
  options.rig = test::scratch_dir() / "never-read" / "rig.json";
  options.out = test::scratch_dir() / "shot";
  options.yaw_deg = -90;
  const Error e = test::capture_error([&] { synthesise_shot(context, options); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_NE(e.message().find("(--yaw)"), std::string::npos) << e.message();
}

}  // namespace
}  // namespace facelab
