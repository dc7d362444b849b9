// Loading a ModelFile into OpenCV's dnn. Internal to the model .cpp files: it includes OpenCV's dnn header,
// which the plugin layer and the tests need not compile.
#pragma once

#include <string>
#include <vector>

#include <opencv2/dnn.hpp>

#include "model_file.h"

namespace facelab::mediapipe478 {

// OpenCV's network for the file, on its own CPU backend. Throws ModelError naming the path when OpenCV
// rejects the file or the network lacks one of `outputs`.
cv::dnn::Net load_network(const ModelFile& model, const std::vector<std::string>& outputs);

}  // namespace facelab::mediapipe478
