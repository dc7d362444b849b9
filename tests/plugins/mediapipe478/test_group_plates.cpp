// mediapipe478 through the plugin host on synthetic group plates (group_plate.h): faces of the shared
// photographs pasted 36–96 px wide into 1920×1080 frames over texture, some defocused, and the same faces at
// full size. Every face is found once, with its box, and nothing else is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "facelab/json.h"
#include "facelab/plugin_host.h"
#include "group_plate.h"
#include "test_images.h"

namespace facelab {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;
// The issue's bound: each box within 20 % of the placed face (its centre and its width, in face widths).
constexpr double kBoxTolerance = 0.2;

const std::vector<std::string> kPhotos = {"astronaut.png", "obama.jpg", "biden.jpg"};

test::RgbPlate photo(const std::string& name) {
  const test::Rgb8Image image = test::shared_image(name);
  return {image.width, image.height, image.rgb};
}

struct Placement {
  float width, blur_sigma;
};

// The placements in rows of six, 300 px apart, photos taken in turn; returns the placed boxes.
std::vector<std::array<float, 4>> compose(test::RgbPlate& plate, const std::vector<Placement>& placements) {
  std::vector<test::RgbPlate> photos;
  for (const std::string& name : kPhotos) photos.push_back(photo(name));
  std::vector<std::array<float, 4>> boxes;
  for (std::size_t i = 0; i < placements.size(); ++i) {
    const float x = 150 + 300 * float(i % 6) + 37 * float(i / 6 % 2), y = 120 + 330 * float(i / 6);
    const std::size_t p = i % photos.size();
    boxes.push_back(test::paste_face(plate, photos[p], test::reference_face(kPhotos[p]).box, placements[i].width, x,
                                     y, placements[i].blur_sigma));
  }
  return boxes;
}

// Each placed face matched by exactly one detection within kBoxTolerance, and no detection left over.
void expect_found_once(const std::vector<FaceBox>& found, const std::vector<std::array<float, 4>>& placed,
                       const std::vector<Placement>& placements) {
  std::vector<bool> used(found.size(), false);
  for (std::size_t i = 0; i < placed.size(); ++i) {
    const std::array<float, 4>& b = placed[i];
    const double w = b[2] - b[0];
    int match = -1;
    for (std::size_t j = 0; j < found.size(); ++j) {
      const FaceBox& f = found[j];
      if (std::abs(0.5 * (f.x0 + f.x1 - b[0] - b[2])) <= kBoxTolerance * w &&
          std::abs(0.5 * (f.y0 + f.y1 - b[1] - b[3])) <= kBoxTolerance * w &&
          std::abs((f.x1 - f.x0) - w) <= kBoxTolerance * w) {
        EXPECT_EQ(match, -1) << "face " << i << " (" << w << " px) found twice";
        match = int(j);
        used[j] = true;
      }
    }
    EXPECT_GE(match, 0) << "face " << i << ": " << w << " px wide at (" << b[0] << ", " << b[1] << "), blur sigma "
                        << placements[i].blur_sigma << " px, not found";
  }
  for (std::size_t j = 0; j < found.size(); ++j)
    EXPECT_TRUE(used[j]) << "a false positive at (" << found[j].x0 << ", " << found[j].y0 << "), "
                         << found[j].x1 - found[j].x0 << " px wide, score " << found[j].score;
}

class GroupPlate : public ::testing::Test {
 protected:
  std::vector<FaceBox> detect(const test::RgbPlate& plate, const std::string& config = "{}") {
    const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
    LandmarkDetector detector(host, "mediapipe478", json::parse_text(config, "config"));
    return detector.detect({plate.width, plate.height, std::size_t(plate.width) * 3, plate.rgb.data()});
  }
};

// 36–64 px wide, a third of them defocused by a Gaussian of a thirtieth of their width (1.2–2.1 px).
std::vector<Placement> small_faces() {
  std::vector<Placement> placements;
  for (float w : {36.f, 40.f, 44.f, 48.f, 52.f, 56.f, 60.f, 64.f, 36.f, 48.f, 64.f, 44.f}) placements.push_back({w, 0});
  for (float w : {36.f, 44.f, 52.f, 64.f, 56.f, 40.f}) placements.push_back({w, w / 30});
  return placements;
}

TEST_F(GroupPlate, FacesFrom36To64PxWideAreEachFoundOnceWithNoFalsePositive) {
  const std::vector<Placement> placements = small_faces();
  test::RgbPlate plate = test::textured_background(kWidth, kHeight, 7);
  const std::vector<std::array<float, 4>> placed = compose(plate, placements);
  expect_found_once(detect(plate), placed, placements);
}

TEST_F(GroupPlate, InSmallTilesTheSameFacesAreEachFoundOnce) {
  // 256 px tiles overlapping by 64 (more than a level's 48 px faces): the 960×540 finest level in 5 × 3.
  const std::vector<Placement> placements = small_faces();
  test::RgbPlate plate = test::textured_background(kWidth, kHeight, 7);
  const std::vector<std::array<float, 4>> placed = compose(plate, placements);
  expect_found_once(detect(plate, R"({"tile_size": 256, "tile_overlap": 64})"), placed, placements);
}

TEST_F(GroupPlate, FacesDefocusedBy3PxAreFoundFrom72PxWide) {
  std::vector<Placement> placements;
  for (float w : {72.f, 80.f, 96.f, 120.f, 88.f, 104.f}) placements.push_back({w, 3});
  test::RgbPlate plate = test::textured_background(kWidth, kHeight, 11);
  const std::vector<std::array<float, 4>> placed = compose(plate, placements);
  expect_found_once(detect(plate), placed, placements);
}

TEST_F(GroupPlate, TheSameFacesAtFullSizeAreStillFound) {
  // The photographs' own widths (94, 277 and 320 px) side by side.
  std::vector<Placement> placements;
  for (const std::string& name : kPhotos) {
    const std::array<float, 4> box = test::reference_face(name).box;
    placements.push_back({box[2] - box[0], 0});
  }
  test::RgbPlate plate = test::textured_background(kWidth, kHeight, 13);
  std::vector<std::array<float, 4>> placed;
  for (std::size_t i = 0; i < kPhotos.size(); ++i)
    placed.push_back(test::paste_face(plate, photo(kPhotos[i]), test::reference_face(kPhotos[i]).box,
                                      placements[i].width, 200 + 600 * float(i), 300, 0));
  expect_found_once(detect(plate), placed, placements);
}

TEST_F(GroupPlate, AnEmptyTexturedPlateHasNoFace) {
  EXPECT_TRUE(detect(test::textured_background(kWidth, kHeight, 17)).empty());
}

}  // namespace
}  // namespace facelab
