#include "model_file.h"

#include <fstream>
#include <iterator>

#include "face_detector.h"
#include "sha256.h"

namespace facelab::mediapipe478 {

ModelFile read_model_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open the model file");
  ModelFile model{path, std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {}), {}};
  if (in.bad()) throw ModelError(path + ": cannot read the model file");
  if (model.bytes.empty()) throw ModelError(path + ": the model file is empty");
  model.sha256 = plugin_support::sha256_hex(model.bytes.data(), model.bytes.size());
  return model;
}

}  // namespace facelab::mediapipe478
