// The surface samples DeviceRig draws for the solve (DESIGN.md §5 "Samples"): a grid of covered pixels anchored to
// the plate, so that a face that moves by a pixel between two linearisations keeps sampling the same pixels; and
// the full-size coverage that a coarse level's face view is built from.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>
#include <utility>

#include "facelab/camera.h"
#include "frame_fixture.h"

namespace facelab {
namespace {

// The plate positions the samples project to: each sample is a covered pixel's centre (x + ½, y + ½) on the
// surface.
std::vector<std::array<double, 2>> sample_positions(test::RenderedFrame& frame, const SurfaceSamples& samples) {
  const DeviceRig::HostCopies host = frame.device->read();
  std::vector<std::array<double, 2>> positions;
  for (int s = 0; s < samples.count(); ++s) {
    const float b1 = samples.barycentrics[2 * s], b2 = samples.barycentrics[2 * s + 1];
    const double w[3] = {1.0 - b1 - b2, b1, b2};
    Vec3 x{0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      const int v = frame.rig->triangles[3 * samples.triangles[s] + k];
      for (int c = 0; c < 3; ++c) x[c] += w[k] * host.camera_positions[3 * v + c];
    }
    const auto uv = project(frame.camera, x);
    positions.push_back({uv[0], uv[1]});
  }
  return positions;
}

// The plate pixels (x, y) they sit on.
std::set<std::pair<int, int>> sample_pixels(test::RenderedFrame& frame, const SurfaceSamples& samples) {
  std::set<std::pair<int, int>> pixels;
  for (const auto& uv : sample_positions(frame, samples))
    pixels.insert({static_cast<int>(std::floor(uv[0])), static_cast<int>(std::floor(uv[1]))});
  return pixels;
}

int common_stride(const std::set<std::pair<int, int>>& pixels) {
  int g = 0;
  for (const auto& [x, y] : pixels) g = std::gcd(g, std::gcd(x, y));
  return g;
}

TEST(DeviceRigSamples, GridIsAnchoredToThePlateSoAMovedFaceKeepsItsPixels) {
  test::RenderedFrame frame;
  test::FrameState state = frame.truth;
  frame.evaluate(state);
  const std::set<std::pair<int, int>> first = sample_pixels(frame, frame.device->draw_samples(frame.camera, 500));
  const int stride = common_stride(first);
  ASSERT_GT(first.size(), 300u);
  EXPECT_GE(stride, 2) << "the samples are not on a grid of the plate's pixels";
  const int x0 = frame.device->sample_window(frame.camera, 0).x0;
  state.pose.translation[0] += 0.1;  // the face moves sideways: its region starts at another pixel
  frame.evaluate(state);
  ASSERT_NE(frame.device->sample_window(frame.camera, 0).x0 % stride, x0 % stride);
  const std::set<std::pair<int, int>> moved = sample_pixels(frame, frame.device->draw_samples(frame.camera, 500));
  ASSERT_GT(moved.size(), 300u);
  EXPECT_EQ(common_stride(moved) % stride, 0) << "the moved face samples another grid";
}

// With few samples for a large face, the covered pixels are counted on a probe grid and only the sample grid is
// rasterised, through a camera whose pixel centres are the grid's: the samples still sit at their pixels' centres
// and their count is about the budget.
TEST(DeviceRigSamples, ASparseGridIsRasterisedAtItsOwnPixelCentres) {
  test::RenderedFrame frame;
  frame.evaluate(frame.truth);
  const int budget = 200;
  const SurfaceSamples samples = frame.device->draw_samples(frame.camera, budget);
  const PixelRegion region = frame.device->sample_window(frame.camera, 1);
  ASSERT_GE(region.pixel_count(), 16 * budget) << "the face is too small for the probe grid";
  EXPECT_GT(samples.count(), budget / 4);
  EXPECT_LE(samples.count(), budget + budget / 10);
  double worst = 0;
  for (const auto& uv : sample_positions(frame, samples))
    for (int c = 0; c < 2; ++c) worst = std::max(worst, std::fabs(uv[c] - (std::floor(uv[c]) + 0.5)));
  std::printf("%d samples for a budget of %d, farthest %.4f px from its pixel's centre\n", samples.count(), budget,
              worst);
  EXPECT_LT(worst, 0.05);
}

// The coverage of a coarse level's face view: the pixels the face region shows, less those an occluder hides.
TEST(DeviceRigSamples, CoverageIsTheFacesPixelsLessWhatAnOccluderHides) {
  test::RenderedFrame frame;
  frame.evaluate(frame.truth);
  const PixelRegion region = frame.device->sample_window(frame.camera, 2);
  const std::vector<std::uint8_t> covered = frame.device->coverage(frame.camera, region);
  ASSERT_EQ(covered.size(), std::size_t(region.pixel_count()));
  const long face = std::accumulate(covered.begin(), covered.end(), 0L);
  EXPECT_GT(face, region.pixel_count() / 3);
  EXPECT_LT(face, region.pixel_count());
  // A holdout (depth 0) over the left half of the plate hides the face's pixels there, and only there.
  const int mid = frame.camera.width / 2;
  std::vector<float> occluder(std::size_t(frame.camera.width) * frame.camera.height,
                              std::numeric_limits<float>::infinity());
  for (int y = 0; y < frame.camera.height; ++y)
    for (int x = 0; x < mid; ++x) occluder[std::size_t(y) * frame.camera.width + x] = 0.0f;
  const std::vector<std::uint8_t> held_out = frame.device->coverage(frame.camera, region, &occluder);
  long left = 0;
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) {
      const std::size_t i = std::size_t(y - region.y0) * region.width() + (x - region.x0);
      left += x < mid && covered[i];
      EXPECT_EQ(held_out[i], x < mid ? 0 : covered[i]) << x << ", " << y;
    }
  EXPECT_GT(left, 0) << "the holdout should cover some of the face";
}

}  // namespace
}  // namespace facelab
