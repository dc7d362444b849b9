// Synthetic group plates, the ground truth for finding faces of every size: faces of the shared photographs
// pasted at known places and widths over a textured background, some of them blurred. Used by the tests
// and by bench/landmarks (which compiles this file too); OpenCV stays inside the .cpp.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace facelab::test {

// 8-bit RGB, top row first, rows packed (3 × width bytes).
struct RgbPlate {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

// Smooth noise in muted colours, blobs from 256 px down to 2 px wide: texture at every scale a detector
// looks at, with nothing face-like placed on purpose.
RgbPlate textured_background(int width, int height, unsigned seed);

// Pastes the face of `photo` whose box (the detector's box on the photo, [x0, y0, x1, y1]) is `face_box`, so
// that the box becomes `width` wide with its top-left corner at (x, y): scaled (area-averaged when shrunk),
// blended in through a soft ellipse around the head, then blurred by a Gaussian of `blur_sigma` plate pixels
// (defocus) over the head and its surroundings. Returns the placed box.
std::array<float, 4> paste_face(RgbPlate& plate, const RgbPlate& photo, const std::array<float, 4>& face_box,
                                float width, float x, float y, float blur_sigma);

// `image` shrunk by `scale` (area-averaged) and placed with its top-left corner at (x, y) in a black plate of
// width × height, then blurred by a Gaussian of `blur_sigma` plate pixels: a shot seen from farther away.
// Continuous coordinates map as plate = scale · image + (x, y) when scale · the image's size is whole.
RgbPlate placed_smaller(const RgbPlate& image, double scale, int x, int y, int width, int height,
                        float blur_sigma = 0);

}  // namespace facelab::test
