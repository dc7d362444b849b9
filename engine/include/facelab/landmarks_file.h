// Landmark files: facelab.landmarks/1 JSON (DESIGN.md §8), what `facelab_batch landmarks` writes and the
// `file` plugin reads back, and the plain CSV that studios export rotoscoped landmarks as (docs/plugins.md).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace facelab {

struct LandmarkProducer {
  std::string plugin;
  std::string version;
  std::string model_sha256;  // the plugin's model_id
};

struct FaceLandmarks {
  std::optional<std::string> actor;  // null until detections are associated with the shot's actors
  int track = 0;
  std::array<double, 4> box{};       // [x0, y0, x1, y1], continuous pixel coordinates
  std::optional<double> presence;
  std::vector<double> points;        // point count × dimensions; a missing point is NaN (null in the file)
  std::vector<double> confidence;    // one per point; 0 for a missing point
};

struct LandmarkFrame {
  int frame = 0;  // plate frame number
  std::vector<FaceLandmarks> faces;
};

struct LandmarkFile {
  LandmarkProducer producer;
  std::array<int, 2> image_size{};  // width, height of the images the positions refer to
  std::string layout;               // "ibug68", "mediapipe478", ...
  int point_count = 0;
  int dimensions = 2;               // 2: [u, v]; 3: [u, v, z]
  std::vector<LandmarkFrame> frames;  // increasing frame numbers

  const LandmarkFrame* find(int frame) const;  // nullptr when the file has no entry for it
};

// Reads and validates facelab.landmarks/1: every face of the file has point_count points of one
// dimensionality and as many confidences, boxes are ordered, frames increase. Errors name file and key.
LandmarkFile read_landmarks_file(const std::filesystem::path& path);

// Writes facelab.landmarks/1 atomically (temp file + rename). Error(kValidation) when a face's arrays do
// not match point_count and dimensions.
void write_landmarks_file(const std::filesystem::path& path, const LandmarkFile& file);

// Reads the CSV form: a header row naming the columns frame, point, u, v (required) and actor, z,
// confidence (optional; confidence defaults to 1), then one row per point. Faces are one per actor value
// within a frame, in order of appearance; points not listed are missing; each face's box is its points'
// bounds. `layout`, `point_count` and `dimensions` are what the caller expects; a point index outside
// point_count, a z column for 2D or its lack for 3D, or a bad number is Error(kFormat) naming the line.
LandmarkFile read_landmarks_csv(const std::filesystem::path& path, const std::string& layout, int point_count,
                                int dimensions);

}  // namespace facelab
