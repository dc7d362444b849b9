// Wavefront OBJ reading for rigs: the neutral in full (positions, UVs, faces with their uv ids) and
// targets by their positions only, each checked against the neutral's faces. Internal to the rig module.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace facelab::rig_obj {

struct ObjMesh {
  std::vector<float> positions;               // vertex_count × 3 (`v`)
  std::vector<float> uvs;                     // uv_count × 2 (`vt`)
  std::vector<std::int32_t> face_starts;      // face_count + 1 offsets into the corner arrays
  std::vector<std::int32_t> corner_vertices;  // 0-based vertex id of every face corner, in file order
  std::vector<std::int32_t> corner_uvs;       // 0-based uv id of every face corner
  // The `f` and `vt` lines exactly as written (each ended by '\n'): a target has the neutral's topology
  // when it repeats them, which a byte comparison checks far faster than parsing its faces again.
  std::string topology_lines;

  int vertex_count() const { return static_cast<int>(positions.size() / 3); }
  int face_count() const { return static_cast<int>(face_starts.size()) - 1; }
};

// Reads every `v`, `vt` and `f` line (other statements are ignored). Faces need a uv on every corner and
// in-range ids; negative (relative) ids are resolved. Errors name `path`, with `key` as their key.
ObjMesh read_obj(const std::filesystem::path& path, const std::string& key);

// Reads the `v` positions of a target OBJ into `positions` (neutral.vertex_count() × 3) and checks that
// its `f` and `vt` lines are the neutral's. Error(kValidation) naming `path` and `key` when they differ.
void read_target_positions(const std::filesystem::path& path, const std::string& key, const ObjMesh& neutral,
                           float* positions);

}  // namespace facelab::rig_obj
