// The shot description, format facelab.shot/1 (DESIGN.md §8): plates, camera, actors and solve options.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/json.h"
#include "facelab/plates.h"

namespace facelab {

struct ActorHint {
  int frame = 0;
  std::array<double, 4> box{};  // [x0, y0, x1, y1], continuous pixel coordinates
};

// The range of an actor's specular scale (ActorSpec::specular): [0, kMaxSpecular], for the shot, synth and the
// solve's box alike.
constexpr double kMaxSpecular = 10.0;

struct ActorSpec {
  std::string name;
  std::filesystem::path rig;         // resolved against the shot file's folder
  // "unknown" (fit identity), "rig" (personalised rig), or a resolved path to a solution to reuse.
  std::string identity = "unknown";
  std::optional<ActorHint> hint;
  std::string landmark_plugin;       // actors[].landmarks.plugin; empty = the policy's default
  json::Value landmarks_config;      // the whole actors[].landmarks object, for the plugin
  // actors[].specular: the scale of the image model's white specular lobe (docs/design.md §5): 1 skin's
  // Fresnel reflectance, 0 the Lambertian model, more for oily skin. The solve's start, solved by a stage
  // that frees "specular".
  double specular = 1.0;
};

struct Shot {
  std::filesystem::path file;        // the shot.json read (absolute)
  std::string name;
  PlateSource plates;                // path resolved against the shot file's folder
  std::optional<std::filesystem::path> matte;
  std::array<int, 2> frames{};       // inclusive [first, last] plate frame numbers to solve; when the
                                     // file omits them, the plate's whole range (read_shot must open it)
  std::array<long, 2> fps{24, 1};    // rational num/den (a plain number n is stored as {n·1000, 1000}
                                     // when fractional, {n, 1} when integral)
  Intrinsics camera;                 // for the shot's width × height
  std::vector<ActorSpec> actors;
  json::Value solve = json::Value::object();  // the `solve` section, read by the policy

  const ActorSpec& actor(const std::string& name) const;  // throws Error(kUsage) naming the shot
};

// Reads and validates shot.json: missing/mistyped keys, an inverted or out-of-plate frame range, a missing
// plate file or rig, duplicate actor names, a hint frame outside `frames`, an empty hint box: each an Error
// naming file and key. `check_plates` also opens the plates (and matte) to check the range and resolution
// against them; a camera given for a proportionally larger or smaller plate (a proxy) is scaled to it.
Shot read_shot(const std::filesystem::path& path, bool check_plates = true);

// Writes a shot (paths written relative to the folder of `path`), atomically.
void write_shot(const std::filesystem::path& path, const Shot& shot);

}  // namespace facelab
