// The compiled rig cache (DESIGN.md §8): a rig's parsed meshes as one binary entry under
// cache_root()/rigs, so that a load reads its arrays in one pass instead of parsing every OBJ.
#pragma once

#include <cstdint>
#include <filesystem>

#include "facelab/rig.h"

namespace facelab::rig_cache {

// Fills the mesh part of `rig` (vertex and face counts, neutral, topology, UVs, deltas, hashes) from the
// entry at `path`. The entry must carry `key`, and the expression and identity counts of the names
// already in `rig`. Returns false, and leaves `rig` unchanged, when there is no usable entry: a missing
// one silently, a corrupt, truncated or other-version one with a warning saying why.
bool read(const std::filesystem::path& path, std::uint64_t key, Rig& rig);

// Writes the mesh part of `rig` atomically; Error(kIo) naming the path when it cannot.
void write(const std::filesystem::path& path, std::uint64_t key, const Rig& rig);

}  // namespace facelab::rig_cache
