#include "test_images.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "facelab/plates.h"
#include "support/test_support.h"

namespace facelab::test {
namespace {

Plates open(const std::string& relative) {
  PlateSource source;
  source.path = shared_path(relative);
  return Plates(source);
}

Rgb8Image read_frame(Plates& plates, int frame) {
  return {plates.width(), plates.height(), plates.frame_srgb8(frame)};
}

}  // namespace

Rgb8Image shared_image(const std::string& name) {
  Plates plates = open("images/" + name);
  return read_frame(plates, plates.first_frame());
}

std::vector<Rgb8Image> carphone_frames() {
  Plates plates = open("plates/carphone/carphone.mp4");
  std::vector<Rgb8Image> frames;
  for (int f = plates.first_frame(); f <= plates.last_frame(); ++f) frames.push_back(read_frame(plates, f));
  return frames;
}

ReferenceFace reference_face(const std::string& image) {
  // The names of make_reference.py's key points: eye corners, nose tip, mouth corners, iris centres.
  static const std::map<std::string, int> kIndex = {
      {"nose_tip", 1},        {"right_eye_outer", 33}, {"right_eye_inner", 133},
      {"left_eye_inner", 362}, {"left_eye_outer", 263}, {"mouth_right", 61},
      {"mouth_left", 291},    {"right_iris", 468},     {"left_iris", 473}};
  std::ifstream in(MEDIAPIPE478_REFERENCE_FACES);
  const nlohmann::json entry = nlohmann::json::parse(in).at("images").at(image);
  ReferenceFace face;
  face.box = entry.at("box").get<std::array<float, 4>>();
  for (const auto& [name, uv] : entry.at("points").items()) face.points[kIndex.at(name)] = uv.get<std::array<float, 2>>();
  return face;
}

}  // namespace facelab::test
