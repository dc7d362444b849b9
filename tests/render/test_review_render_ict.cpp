// Review renders on the ICT rig: the files per frame, the multi-layer EXR's channels and windows as
// DESIGN.md §8 specifies, a ground-truth render over the clean synthetic plates leaving no residual (also with a
// key light's cast shadows), and over the noisy ones leaving the noise, plate − render.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "facelab/compute.h"
#include "facelab/plates.h"
#include "facelab/review_render.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

// A 3-frame synthetic shot, its ground truth rendered for review over the plates before noise.
class ReviewOfGroundTruth : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path dir = test::scratch_dir();
    compute::Context context;
    SynthOptions synth;
    synth.rig = test::ict_rig_path();
    synth.out = dir / "synthetic";
    synth.frames = 3;
    synth.width = 160;
    synth.height = 120;
    synth.keep_clean = true;
    shot_files_ = synthesise_shot(context, synth);

    Shot shot = read_shot(shot_files_.shot);
    shot.plates.path = shot_files_.clean_plates;
    out_ = dir / "review";
    ReviewOptions options;
    options.out = out_;
    options.frames = std::array<int, 2>{2, 3};
    summary_ =
        render_review(context, shot, read_solution(shot_files_.ground_truth), shot_files_.ground_truth, options);
  }

  SynthResult shot_files_;
  fs::path out_;
  ReviewSummary summary_;
};

std::unique_ptr<OIIO::ImageInput> open_exr(const fs::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) ADD_FAILURE() << "cannot open " << path << ": " << OIIO::geterror();
  return in;
}

int channel(const OIIO::ImageSpec& spec, const std::string& name) {
  const auto it = std::find(spec.channelnames.begin(), spec.channelnames.end(), name);
  return it == spec.channelnames.end() ? -1 : static_cast<int>(it - spec.channelnames.begin());
}

TEST_F(ReviewOfGroundTruth, WritesShadedWireAndLayersForEachFrameOfTheRange) {
  EXPECT_EQ(summary_.rendered, 2);
  EXPECT_EQ(summary_.skipped, 0);
  for (const char* name : {"actor1.shaded.0002.png", "actor1.wire.0002.png", "actor1.0002.exr",
                           "actor1.shaded.0003.png", "actor1.wire.0003.png", "actor1.0003.exr"})
    EXPECT_TRUE(fs::is_regular_file(out_ / name)) << name;
  EXPECT_FALSE(fs::exists(out_ / "actor1.0001.exr")) << "frame 1 is outside --frames 2-3";
}

TEST_F(ReviewOfGroundTruth, OverlaysAreEightBitPlateSizedImages) {
  auto in = OIIO::ImageInput::open((out_ / "actor1.wire.0002.png").string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().width, 160);
  EXPECT_EQ(in->spec().height, 120);
  EXPECT_EQ(in->spec().nchannels, 3);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
}

TEST_F(ReviewOfGroundTruth, ExrHasTheReviewChannelsWithUintTriangleIds) {
  auto in = open_exr(out_ / "actor1.0002.exr");
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  for (const char* name : {"R", "G", "B", "A", "depth.Z", "triangle.id", "mask.Y", "residual.R", "residual.G", "residual.B"})
    EXPECT_GE(channel(spec, name), 0) << name;
  EXPECT_EQ(spec.nchannels, 10);
  EXPECT_EQ(spec.channelformat(channel(spec, "triangle.id")), OIIO::TypeDesc::UINT);
  EXPECT_EQ(spec.channelformat(channel(spec, "R")), OIIO::TypeDesc::FLOAT);
}

TEST_F(ReviewOfGroundTruth, ExrDisplayWindowIsThePlateAndDataWindowTheRenderedRegion) {
  auto in = open_exr(out_ / "actor1.0002.exr");
  ASSERT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.full_x, 0);
  EXPECT_EQ(spec.full_y, 0);
  EXPECT_EQ(spec.full_width, 160);
  EXPECT_EQ(spec.full_height, 120);
  EXPECT_GE(spec.x, 0);
  EXPECT_GE(spec.y, 0);
  EXPECT_LE(spec.x + spec.width, 160);
  EXPECT_LE(spec.y + spec.height, 120);
  EXPECT_LT(long(spec.width) * spec.height, 160L * 120) << "the data window should be the head's region only";
}

TEST_F(ReviewOfGroundTruth, TriangleIdsDepthAndMaskAgreePixelByPixel) {
  auto in = open_exr(out_ / "actor1.0003.exr");
  ASSERT_TRUE(in);
  const OIIO::ImageSpec spec = in->spec();
  const long n = long(spec.width) * spec.height;
  std::vector<std::uint32_t> ids(n);
  std::vector<float> mask(n), depth(n), alpha(n);
  const int id = channel(spec, "triangle.id");
  ASSERT_TRUE(in->read_image(0, 0, id, id + 1, OIIO::TypeDesc::UINT, ids.data()));
  const int m = channel(spec, "mask.Y"), z = channel(spec, "depth.Z"), a = channel(spec, "A");
  ASSERT_TRUE(in->read_image(0, 0, m, m + 1, OIIO::TypeDesc::FLOAT, mask.data()));
  ASSERT_TRUE(in->read_image(0, 0, z, z + 1, OIIO::TypeDesc::FLOAT, depth.data()));
  ASSERT_TRUE(in->read_image(0, 0, a, a + 1, OIIO::TypeDesc::FLOAT, alpha.data()));
  long covered = 0;
  for (long i = 0; i < n; ++i) {
    ASSERT_EQ(ids[i] > 0, mask[i] == 1.0f) << "pixel " << i;
    ASSERT_EQ(alpha[i], mask[i]) << "pixel " << i;
    ASSERT_EQ(depth[i] > 0, ids[i] > 0) << "pixel " << i;
    ASSERT_LE(ids[i], 52220u) << "pixel " << i;
    covered += ids[i] > 0;
  }
  EXPECT_GT(covered, n / 4);
}

// The largest |residual| and the brightest render value inside a review EXR's mask.
struct InsideTheMask {
  double worst_residual = 0, brightest = 0;
};

InsideTheMask inside_the_mask(const fs::path& path) {
  InsideTheMask result;
  auto in = open_exr(path);
  if (!in) return {1e30, 0};
  const OIIO::ImageSpec spec = in->spec();
  const long n = long(spec.width) * spec.height;
  std::vector<float> pixels(std::size_t(n) * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    ADD_FAILURE() << "cannot read " << path;
    return {1e30, 0};
  }
  const int m = channel(spec, "mask.Y"), r = channel(spec, "residual.R"), rgb = channel(spec, "R");
  for (long i = 0; i < n; ++i) {
    const float* p = &pixels[std::size_t(i) * spec.nchannels];
    if (p[m] == 0.0f) continue;
    for (int c = 0; c < 3; ++c) {
      result.worst_residual = std::max(result.worst_residual, double(std::abs(p[r + c])));
      result.brightest = std::max(result.brightest, double(p[rgb + c]));
    }
  }
  return result;
}

TEST_F(ReviewOfGroundTruth, ResidualOverTheCleanPlatesIsZeroInsideTheMask) {
  const InsideTheMask result = inside_the_mask(out_ / "actor1.0002.exr");
  EXPECT_LE(result.worst_residual, 1e-4);
  EXPECT_GT(result.brightest, 0.05) << "the render itself must not be black";
}

// A ground truth with a key (synth key_shadows): the review shades with the actor's key and its cast shadows, as
// synth did, so it leaves no residual either; with the key left out, the lit side would differ by up to a·K.
TEST(ReviewOfKeyShadowGroundTruth, ResidualOverTheCleanPlateIsZeroInsideTheMask) {
  const fs::path dir = test::scratch_dir();
  compute::Context context;
  SynthOptions synth;
  synth.rig = test::ict_rig_path();
  synth.out = dir / "synthetic";
  synth.frames = 1;
  synth.width = 120;
  synth.height = 90;
  synth.identity_modes = 0;
  synth.keep_clean = true;
  synth.key_shadows = true;
  const SynthResult files = synthesise_shot(context, synth);
  Shot shot = read_shot(files.shot);
  shot.plates.path = files.clean_plates;
  ReviewOptions options;
  options.out = dir / "review";
  render_review(context, shot, read_solution(files.ground_truth), files.ground_truth, options);
  EXPECT_LE(inside_the_mask(options.out / "actor1.0001.exr").worst_residual, 1e-4);
}

// The same ground truth over the plates with their sensor noise (σ = 0.005): inside the mask the render is
// the clean plate, so the residual is exactly the noise, noisy − clean, with that sign; outside it is 0.
TEST_F(ReviewOfGroundTruth, ResidualOverTheNoisyPlatesIsTheNoiseInsideTheMaskAndZeroOutside) {
  compute::Context context;
  const Shot shot = read_shot(shot_files_.shot);
  ASSERT_EQ(shot.plates.path, shot_files_.plates);
  ReviewOptions options;
  options.out = out_.parent_path() / "review-noisy";
  options.frames = std::array<int, 2>{2, 2};
  render_review(context, shot, read_solution(shot_files_.ground_truth), shot_files_.ground_truth, options);

  auto in = open_exr(options.out / "actor1.0002.exr");
  ASSERT_TRUE(in);
  const OIIO::ImageSpec spec = in->spec();
  std::vector<float> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
  PlateSource noisy_source, clean_source;
  noisy_source.path = shot_files_.plates;
  clean_source.path = shot_files_.clean_plates;
  Plates noisy_plates(noisy_source), clean_plates(clean_source);
  const Image& noisy = noisy_plates.frame(2);
  const Image& clean = clean_plates.frame(2);

  const int m = channel(spec, "mask.Y"), r = channel(spec, "residual.R");
  double worst_inside = 0, worst_outside = 0, noise_power = 0;
  long inside = 0, outside = 0;
  for (int y = 0; y < spec.height; ++y)
    for (int x = 0; x < spec.width; ++x) {
      const float* p = &pixels[(std::size_t(y) * spec.width + x) * spec.nchannels];
      const float* n = noisy.pixel(spec.x + x, spec.y + y);
      const float* c = clean.pixel(spec.x + x, spec.y + y);
      const bool covered = p[m] != 0.0f;
      (covered ? inside : outside) += 1;
      for (int k = 0; k < 3; ++k) {
        if (covered) {
          worst_inside = std::max(worst_inside, double(std::abs(p[r + k] - (n[k] - c[k]))));
          noise_power += double(n[k] - c[k]) * (n[k] - c[k]);
        } else {
          worst_outside = std::max(worst_outside, double(std::abs(p[r + k])));
        }
      }
    }
  std::cout << "over the noisy plate: residual within " << worst_inside << " of noisy − clean on " << inside
            << " covered pixels (noise RMS " << std::sqrt(noise_power / (3.0 * inside)) << "), largest outside "
            << worst_outside << " on " << outside << "\n";
  ASSERT_GT(inside, 0);
  ASSERT_GT(outside, 0) << "the data window should reach beyond the head";
  EXPECT_GT(std::sqrt(noise_power / (3.0 * inside)), 0.004) << "the residual to check is the noise, σ = 0.005";
  EXPECT_LE(worst_inside, 1e-4) << "residual = plate − render inside the mask";
  EXPECT_EQ(worst_outside, 0.0) << "no residual outside the mask";
}

}  // namespace
}  // namespace facelab
