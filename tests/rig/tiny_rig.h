// Fixtures of the rig tests: a tiny facelab.rig/1 rig written into a test's scratch folder (5 vertices, a
// quad and a triangle, two expressions, two identity modes) so that each test can break exactly one thing,
// and a cache root of the test's own.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "facelab/json.h"

namespace facelab::test {

// OBJ text of the tiny mesh with every vertex moved by `offset` along x (0: the neutral). `faces` replaces
// the f lines; `vertex_count` below 5 drops the last vertices.
std::string tiny_obj(float offset, const std::string& faces = "f 1/1 2/2 3/3 4/4\nf 2/2 5/5 3/3\n",
                     int vertex_count = 5);

class TinyRig {
 public:
  // Writes the neutral and the targets (expression k moves by k + 1, identity mode k by (k + 1) / 10).
  explicit TinyRig(std::filesystem::path dir);

  // rig.json's content; edit it, then write().
  json::Value doc;
  std::filesystem::path write() const;
  std::filesystem::path file(const std::string& name) const { return dir_ / name; }

 private:
  std::filesystem::path dir_;
};

// Points FACELAB_CACHE at `root` for its lifetime, so that cache hits and misses depend on one test alone.
class ScopedCacheRoot {
 public:
  explicit ScopedCacheRoot(const std::filesystem::path& root);
  ~ScopedCacheRoot();
  ScopedCacheRoot(const ScopedCacheRoot&) = delete;
  ScopedCacheRoot& operator=(const ScopedCacheRoot&) = delete;

 private:
  std::optional<std::string> previous_;
};

}  // namespace facelab::test
