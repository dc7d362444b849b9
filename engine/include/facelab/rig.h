// The rig model (DESIGN.md §5, format facelab.rig/1): neutral mesh, triangulated topology with UVs,
// expression and identity deltas, landmark sets, regions and jaw contours, plus its compiled binary cache.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace facelab {

struct RigRegion {
  // Inclusive ranges as in rig.json; a region given as a vertex list has faces empty and `vertex_list` set.
  int first_vertex = 0, last_vertex = -1;
  int first_face = 0, last_face = -1;
  std::vector<int> vertex_list;
};

struct Rig {
  std::string name;
  std::string units;              // "cm" for ICT
  std::filesystem::path source;   // the rig.json it was read from (absolute)
  std::filesystem::path materials;  // the MTL rig.json names (absolute; empty if none); FaceLab never reads it

  int vertex_count = 0;
  std::vector<float> neutral;     // vertex_count × 3 (x, y, z), rig space

  // Topology, read once from the neutral (every target must repeat it).
  int face_count = 0;                       // OBJ faces
  std::vector<std::int32_t> first_triangle; // face_count + 1 entries: triangles of face f are
                                            // [first_triangle[f], first_triangle[f+1])
  std::vector<std::int32_t> triangles;      // triangle_count × 3 vertex ids; quad (a,b,c,d) → (a,b,c),(a,c,d)
  std::vector<float> uvs;                   // uv_count × 2, the OBJ's vt (every face corner has one)
  std::vector<std::int32_t> triangle_uvs;   // triangle_count × 3 uv ids, parallel to `triangles`
  int triangle_count() const { return static_cast<int>(triangles.size() / 3); }

  // Shape-major deltas against the neutral: deltas[s][v*3 + c] flattened as s*vertex_count*3 + v*3 + c.
  std::vector<std::string> expression_names;  // rig.json order
  std::vector<float> expression_deltas;       // expression_count × vertex_count × 3
  std::vector<std::string> identity_names;
  std::vector<float> identity_deltas;         // identity_count × vertex_count × 3
  float identity_weight_stddev = 1.0f;
  int identity_solver_modes = 0;              // modes the solver uses (≤ identity count)
  int expression_count() const { return static_cast<int>(expression_names.size()); }
  int identity_count() const { return static_cast<int>(identity_names.size()); }

  std::map<std::string, std::vector<int>> landmarks;      // set name → vertex ids ("ibug68", ...)
  std::map<std::string, RigRegion> regions;               // "face", "head_neck", ...
  std::map<std::string, std::vector<std::vector<int>>> contours;  // "jaw", "jaw_forward" → 17 lists

  // Hash of the triangulated topology (triangles + uv ids): recorded wherever triangle ids are stored.
  std::string topology_hash;
  // Hash of everything above that evaluation depends on (positions, deltas and their names, topology,
  // UVs): `rig_hash`. It covers the identity modes that were loaded, so it depends on identity_modes.
  std::string content_hash;

  int expression_index(const std::string& name) const;  // -1 when absent
  // Identity modes a solve works with: the solver's, or all of a known identity's `known` weights when it has
  // more (up to the modes this rig holds): a known identity has no columns, so it is never cut.
  int solve_identity_modes(std::size_t known = 0) const;
  const RigRegion& region(const std::string& name) const;  // throws Error(kValidation) naming the rig
};

struct RigLoadOptions {
  // Use the compiled cache under cache_root()/rigs (written on a miss). Off: always parse the OBJs.
  bool use_cache = true;
  // Identity modes to read (from the start of rig.json's list); -1 reads all of them. The solver needs
  // identity_solver_modes; synthetic-data generators may want every mode.
  int identity_modes = -1;
};

// Where the time of one load went: for `facelab_batch rig` and bench/rig_load.
struct RigLoadTimings {
  bool from_cache = false;   // the compiled cache was used (else the OBJs were parsed)
  double description_ms = 0; // rig.json, and the cache key from every source file's size and mtime
  double neutral_ms = 0;     // parsing the neutral OBJ (positions, UVs, faces) and triangulating it
  double topology_check_ms = 0;  // building the neutral as an OpenMesh halfedge mesh (manifold check)
  double targets_ms = 0;     // parsing the expression and identity OBJs (in parallel) into deltas
  double hashes_ms = 0;      // topology and content hashes
  double cache_ms = 0;       // reading the cache entry, or writing it after a parse
  double total_ms = 0;
};

// Reads rig.json and its meshes, validates them (every target has the neutral's vertex count and faces,
// names unique, indices in range) and returns the rig. Errors name the offending file and key: for a
// target OBJ, file() is the OBJ and key() the rig.json key that names it ("expressions[3].file").
// `timings`, when given, receives where the time went.
Rig load_rig(const std::filesystem::path& rig_json, const RigLoadOptions& options = {},
             RigLoadTimings* timings = nullptr);

// Parses the OBJs (ignoring any cache) and writes the compiled cache; returns the cache file's path.
std::filesystem::path compile_rig(const std::filesystem::path& rig_json, const RigLoadOptions& options = {});

// Where load_rig looks for the compiled cache of `rig_json` (key: the source files' paths, sizes and
// modification times; the entry itself records the content hash).
std::filesystem::path rig_cache_path(const std::filesystem::path& rig_json, const RigLoadOptions& options = {});

}  // namespace facelab
