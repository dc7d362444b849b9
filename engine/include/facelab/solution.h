// The solve result, format facelab.solution/1 (DESIGN.md §8): per actor its identity, albedo, light, key light and
// per-frame pose, weights and status. Also the format of ground truth (gt.json). Written atomically.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/key_light.h"

namespace facelab {

enum class FrameStatus { kOk, kNoFace, kOccluded, kFailed };
const char* to_string(FrameStatus status);
FrameStatus parse_frame_status(const std::string& text);  // throws Error(kFormat)

using Light = std::vector<std::array<double, 3>>;  // 9 rows of RGB SH coefficients (DESIGN.md §5)

struct SolvedFrame {
  int frame = 0;
  FrameStatus status = FrameStatus::kOk;
  std::string reason;                     // why it failed (status kFailed)
  std::optional<Pose> pose;               // null when not ok
  std::vector<double> weights;            // empty when not ok; expression order of the actor
  std::optional<Light> light;             // per-frame light, when solved per frame
  std::optional<KeyLight> key;            // per-frame key light (docs/formats.md), when solved per frame
  std::optional<double> cost;
  std::optional<double> landmark_error_px;
};

struct SolvedActor {
  std::string name;
  std::string rig;                        // as written (relative to the solution file)
  std::string rig_hash;
  std::vector<std::string> expressions;
  std::vector<double> identity;           // may be shorter than the rig's modes: the rest are 0
  std::string albedo;                     // file name of the albedo EXR, relative; may be empty
  std::optional<Light> light;             // shared light, when solved per shot
  std::optional<KeyLight> key;            // shared key light, when solved per shot; absent: no key
  double specular = 1.0;                  // the specular lobe's scale the solve shaded with (ActorSpec::specular)
  std::vector<SolvedFrame> frames;

  const SolvedFrame* find_frame(int frame) const;  // nullptr when absent
};

struct Solution {
  std::string shot;                       // path of the shot file, relative to the solution
  std::string producer = std::string("facelab ") + FACELAB_VERSION;
  Intrinsics camera;
  std::vector<SolvedActor> actors;

  const SolvedActor* find_actor(const std::string& name) const;
};

// Errors name the file and key: an ok frame without a pose, weights whose count differs from
// `expressions`, a light that is not 9 × 3, a key whose direction or radiance is not 3 numbers, whose
// direction is zero or whose radiance is negative (a direction not of unit length is normalised), duplicate
// frames, an unknown status.
Solution read_solution(const std::filesystem::path& path);
// Writes with 17 significant digits (round trip) through a temp file + rename.
void write_solution(const std::filesystem::path& path, const Solution& solution);

}  // namespace facelab
