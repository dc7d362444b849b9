#include "tiny_rig.h"

#include <cstdlib>
#include <sstream>

#include "facelab/file.h"

namespace facelab::test {
namespace fs = std::filesystem;

std::string tiny_obj(float offset, const std::string& faces, int vertex_count) {
  static const float kPositions[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5f, 0}};
  std::ostringstream obj;
  obj << "# tiny rig\n";
  for (int v = 0; v < vertex_count; ++v)
    obj << "v " << kPositions[v][0] + offset << " " << kPositions[v][1] << " " << kPositions[v][2] << "\n";
  for (int v = 0; v < 5; ++v) obj << "vt " << 0.1 * v << " " << 0.2 * v << "\n";
  obj << "usemtl M_Face\n" << faces;
  return obj.str();
}

TinyRig::TinyRig(fs::path dir) : dir_(std::move(dir)) {
  write_file_atomic(dir_ / "neutral.obj", tiny_obj(0));
  write_file_atomic(dir_ / "smile.obj", tiny_obj(1));
  write_file_atomic(dir_ / "blink.obj", tiny_obj(2));
  write_file_atomic(dir_ / "id0.obj", tiny_obj(0.1f));
  write_file_atomic(dir_ / "id1.obj", tiny_obj(0.2f));
  doc = json::Value::parse(R"({
    "format": "facelab.rig/1", "name": "tiny", "units": "cm", "axes": {"up": "+y", "forward": "+z"},
    "neutral": "neutral.obj",
    "expressions": [{"name": "smile", "file": "smile.obj"}, {"name": "blink", "file": "blink.obj"}],
    "identity": {"modes": [{"name": "id0", "file": "id0.obj"}, {"name": "id1", "file": "id1.obj"}],
                 "weight_stddev": 1.0, "solver_modes": 1},
    "landmarks": {"ibug68": [0, 4]},
    "regions": {"face": {"vertices": [0, 3], "faces": [0, 0]}, "tip": {"vertices": [4]}},
    "contours": {"jaw": [[0, 1], [4]]}
  })");
}

fs::path TinyRig::write() const {
  const fs::path path = dir_ / "rig.json";
  write_file_atomic(path, json::dump(doc));
  return path;
}

ScopedCacheRoot::ScopedCacheRoot(const fs::path& root) {
  if (const char* previous = std::getenv("FACELAB_CACHE")) previous_ = previous;
  ::setenv("FACELAB_CACHE", root.c_str(), 1);
}

ScopedCacheRoot::~ScopedCacheRoot() {
  if (previous_)
    ::setenv("FACELAB_CACHE", previous_->c_str(), 1);
  else
    ::unsetenv("FACELAB_CACHE");
}

}  // namespace facelab::test
