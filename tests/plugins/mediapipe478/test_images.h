// The shared test images and carphone frames as the 8-bit sRGB that landmark plugins receive, read through
// facelab::Plates as the host reads them, and the hand-checked reference faces of data/reference_faces.json.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace facelab::test {

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

// An image under shared/images/.
Rgb8Image shared_image(const std::string& name);

// Every frame of shared/plates/carphone/carphone.mp4, in order.
std::vector<Rgb8Image> carphone_frames();

struct ReferenceFace {
  std::array<float, 4> box;
  std::map<int, std::array<float, 2>> points;  // mesh point index → (u, v)
};

// The reference face of an image (astronaut.png, obama.jpg, biden.jpg).
ReferenceFace reference_face(const std::string& image);

}  // namespace facelab::test
