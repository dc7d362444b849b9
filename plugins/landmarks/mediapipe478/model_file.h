// An ONNX model read once from disk: its bytes feed both OpenCV's loader (dnn_network.h) and the SHA-256
// that identifies the model in landmark files.
#pragma once

#include <string>
#include <vector>

namespace facelab::mediapipe478 {

struct ModelFile {
  std::string path;
  std::vector<unsigned char> bytes;
  std::string sha256;
};

// Throws ModelError naming the path when the file cannot be read or is empty.
ModelFile read_model_file(const std::string& path);

}  // namespace facelab::mediapipe478
