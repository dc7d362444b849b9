#include "dnn_network.h"

#include <algorithm>

#include "face_detector.h"

namespace facelab::mediapipe478 {

cv::dnn::Net load_network(const ModelFile& model, const std::vector<std::string>& outputs) {
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(model.bytes);
  } catch (const cv::Exception& e) {
    throw ModelError(model.path + ": OpenCV cannot load this ONNX model: " + e.msg);
  }
  if (net.empty()) throw ModelError(model.path + ": OpenCV cannot load this ONNX model");
  const std::vector<std::string> names = net.getLayerNames();
  for (const std::string& output : outputs)
    if (std::find(names.begin(), names.end(), output) == names.end())
      throw ModelError(model.path + ": the model has no output '" + output + "' (is it the right model?)");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

}  // namespace facelab::mediapipe478
