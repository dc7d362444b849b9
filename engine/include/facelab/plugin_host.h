// The plugin host (DESIGN.md §7): finds plugin libraries on the search path, loads them behind the C ABI of
// facelab/plugin/, says which it refused and why, and runs landmark detectors through an RAII wrapper.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "facelab/json.h"

struct facelab_landmark_detector;
struct facelab_loss_term;
struct facelab_host_api;

namespace facelab {

// $FACELAB_PLUGIN_PATH (':'-separated folders), then the executable's ../lib/facelab/plugins. Never a
// plate's or shot's folder: a shot must not be able to bring code along.
std::vector<std::filesystem::path> default_plugin_search_path();

// A data file shipped with FaceLab ("models/x.onnx"): $FACELAB_DATA_PATH (':'-separated), then the
// executable's ../share/facelab, then the source tree's data/. nullopt when none has it.
std::optional<std::filesystem::path> find_data_file(const std::string& relative);

struct LandmarkDetectorInfo {
  std::string name;     // what shot.json's actors[].landmarks.plugin names
  std::string version;  // the plugin's own version
  std::string layout;   // "ibug68", "mediapipe478", ...
  std::string description;
  int point_count = 0;
  int dimensions = 2;   // 2: (u, v); 3: (u, v, z)
  std::filesystem::path library;
};

struct LossTermInfo {
  std::string name;     // what the solve policy's `terms` names
  std::string version;
  std::string description;
  bool device = false;  // a per-sample device term (else host residuals)
  std::uint32_t blocks = 0;  // facelab_block_kind bits
  std::vector<std::string> config_keys;  // "key: meaning (default)"
  std::filesystem::path library;
};

// A library on the search path that is not used, or one registration of it that was refused.
struct RefusedPlugin {
  std::filesystem::path library;
  std::string reason;  // a sentence that names the file
};

// The plugins found on one search path. Libraries are loaded once per process and stay loaded (their
// descriptors are static objects), so several hosts over the same files share them.
class PluginHost {
 public:
  // Looks at every "*.so" file directly in each folder, in order, files sorted by name; a detector name
  // that an earlier file already provides is refused. Folders that do not exist are skipped.
  explicit PluginHost(std::vector<std::filesystem::path> search_path = default_plugin_search_path());

  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }
  const std::vector<LandmarkDetectorInfo>& landmark_detectors() const { return detectors_; }
  const std::vector<RefusedPlugin>& refused() const { return refused_; }

  // Error(kPlugin) naming the detectors that are there (and the search path) when `name` is not.
  const LandmarkDetectorInfo& landmark_detector(const std::string& name) const;

  const std::vector<LossTermInfo>& loss_terms() const { return loss_terms_; }
  // Error(kPlugin) naming the loss terms that are there (and the search path) when `name` is not.
  const LossTermInfo& loss_term(const std::string& name) const;

 private:
  friend class LandmarkDetector;
  friend class LossTerm;
  struct Registered {
    const facelab_landmark_detector* descriptor;
    const facelab_host_api* api;  // the table of the library that registered it
  };

  std::vector<std::filesystem::path> search_path_;
  std::vector<LandmarkDetectorInfo> detectors_;
  std::vector<RefusedPlugin> refused_;
  std::map<std::string, Registered> registered_;
  struct RegisteredLoss {
    const facelab_loss_term* descriptor;
    const facelab_host_api* api;
  };
  std::vector<LossTermInfo> loss_terms_;
  std::map<std::string, RegisteredLoss> registered_losses_;
};

// An 8-bit display-sRGB RGB image, top row first, interleaved, owned by the caller.
struct RgbImageView {
  int width = 0, height = 0;
  std::size_t row_stride = 0;  // bytes per row, >= 3 * width
  const std::uint8_t* rgb = nullptr;
};

// [x0, y0, x1, y1] in continuous pixel coordinates (DESIGN.md §4) and the detector's score in [0, 1].
struct FaceBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double score = 1;
};

struct LandmarkPrediction {
  std::vector<float> points;      // point_count × dimensions; a point with confidence 0 may be NaN
  std::vector<float> confidence;  // point_count, in [0, 1]
  std::optional<float> presence;  // the probability that a face is there, when the plugin knows it
};

// One instance of a landmark detector plugin. Used by one thread at a time; instances are independent.
// A failing plugin call is Error(kPlugin) with the plugin's name and the text it gave host->set_error.
class LandmarkDetector {
 public:
  // `config` is the actor's landmarks object; a relative "path" string in it is made absolute against
  // `config_dir` (the folder of shot.json) before the plugin sees it.
  LandmarkDetector(const PluginHost& host, const std::string& name,
                   const json::Value& config = json::Value::object(),
                   const std::filesystem::path& config_dir = {});
  ~LandmarkDetector();
  LandmarkDetector(LandmarkDetector&&) noexcept;
  LandmarkDetector& operator=(LandmarkDetector&&) noexcept;
  LandmarkDetector(const LandmarkDetector&) = delete;
  LandmarkDetector& operator=(const LandmarkDetector&) = delete;

  const LandmarkDetectorInfo& info() const { return info_; }
  std::string model_id() const;

  // The plate frame number of the images that follow; ignored by plugins that do not need it.
  void set_frame(int frame);
  // Face boxes, best first (all of them: the host grows its array while the plugin says TRUNCATED).
  std::vector<FaceBox> detect(const RgbImageView& image);
  // Face boxes in `region` of the image alone (clipped to the image), in the image's coordinates: the plugin
  // is given that part as an image of its own, so a detector that fits its input to the image (mediapipe478's
  // letterbox, dlib68's upsampling) sees the face at the size the region gives it, and a small face is
  // enlarged from the plate, not from a shrunken frame. Empty when the region misses the image.
  std::vector<FaceBox> detect(const RgbImageView& image, const FaceBox& region);
  // `previous`: this face's points on the previous frame (tracking mode), point_count × dimensions.
  LandmarkPrediction predict(const RgbImageView& image, const FaceBox& box,
                             const std::vector<float>* previous = nullptr);

 private:
  Error failure(const char* call, int status) const;

  LandmarkDetectorInfo info_;
  const facelab_landmark_detector* descriptor_ = nullptr;
  void* instance_ = nullptr;
};

}  // namespace facelab
