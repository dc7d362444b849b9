// face_level_window (linearize.h): a coarse pyramid level as the point-sampled face sees it. Where the face covers
// part of a coarse pixel, the pixel averages the full-size pixels it covers; elsewhere it is the box pyramid's.
#include <gtest/gtest.h>

#include <vector>

#include "facelab/error.h"
#include "facelab/linearize.h"

namespace facelab {
namespace {

// A 6×4 plate: the face (0.8) in columns 0-2, the background (0.2) from column 3 on.
Image plate_with_an_edge() {
  Image plate;
  plate.width = 6;
  plate.height = 4;
  plate.rgb.assign(6 * 4 * 3, 0.2f);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) plate.pixel(x, y)[c] = 0.8f;
  return plate;
}

// Level 1 as the pyramid makes it: 2×2 box averages.
Image box_level(const Image& plate) {
  Image out;
  out.width = plate.width / 2;
  out.height = plate.height / 2;
  out.rgb.assign(std::size_t(out.width) * out.height * 3, 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.pixel(x, y)[c] = 0.25f * (plate.pixel(2 * x, 2 * y)[c] + plate.pixel(2 * x + 1, 2 * y)[c] +
                                      plate.pixel(2 * x, 2 * y + 1)[c] + plate.pixel(2 * x + 1, 2 * y + 1)[c]);
  return out;
}

// The face covers the plate's face pixels exactly.
std::vector<std::uint8_t> face_coverage(const PixelRegion& region) {
  std::vector<std::uint8_t> covered(region.pixel_count(), 0);
  for (int y = region.y0; y < region.y1; ++y)
    for (int x = region.x0; x < region.x1; ++x) covered[std::size_t(y - region.y0) * region.width() + (x - region.x0)] = x < 3;
  return covered;
}

TEST(FaceLevelWindow, APixelTheFaceCoversInPartAveragesTheFacesPixelsOnly) {
  const Image plate = plate_with_an_edge();
  const PixelRegion full{0, 0, 6, 4};
  const Image window = face_level_window(box_level(plate), plate, 1, PixelRegion{0, 0, 3, 2}, face_coverage(full), full);
  // Coarse column 1 holds full-size columns 2 (face) and 3 (background): the box gives 0.5, the face sees 0.8.
  EXPECT_FLOAT_EQ(box_level(plate).pixel(1, 0)[0], 0.5f);
  EXPECT_FLOAT_EQ(window.pixel(1, 0)[0], 0.8f);
  EXPECT_FLOAT_EQ(window.pixel(1, 1)[2], 0.8f);
}

TEST(FaceLevelWindow, PixelsTheFaceCoversWhollyOrNotAtAllKeepTheBoxAverage) {
  const Image plate = plate_with_an_edge();
  const PixelRegion full{0, 0, 6, 4};
  Image coarse = box_level(plate);
  coarse.pixel(0, 0)[0] = 0.7f;  // marks that the wholly covered pixel comes from the pyramid, not the plate
  const Image window = face_level_window(coarse, plate, 1, PixelRegion{0, 0, 3, 2}, face_coverage(full), full);
  EXPECT_FLOAT_EQ(window.pixel(0, 0)[0], 0.7f);
  EXPECT_FLOAT_EQ(window.pixel(2, 0)[0], 0.2f);
}

TEST(FaceLevelWindow, TheWindowIsTheRegionsPixelsClippedToTheLevel) {
  const Image plate = plate_with_an_edge();
  const PixelRegion full{2, 0, 6, 4};
  const Image window = face_level_window(box_level(plate), plate, 1, PixelRegion{1, 0, 5, 2}, face_coverage(full), full);
  ASSERT_EQ(window.width, 2);
  ASSERT_EQ(window.height, 2);
  EXPECT_FLOAT_EQ(window.pixel(0, 0)[0], 0.8f);  // coarse column 1
  EXPECT_FLOAT_EQ(window.pixel(1, 0)[0], 0.2f);  // coarse column 2
}

TEST(FaceLevelWindow, ACoverageOfTheWrongSizeIsRefused) {
  const Image plate = plate_with_an_edge();
  EXPECT_THROW(face_level_window(box_level(plate), plate, 1, PixelRegion{0, 0, 3, 2}, std::vector<std::uint8_t>(5),
                                 PixelRegion{0, 0, 6, 4}),
               Error);
}

}  // namespace
}  // namespace facelab
