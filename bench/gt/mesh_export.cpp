// bench_gt_mesh: the camera-space vertices of every actor and ok frame of a ground truth (facelab.solution/1),
// evaluated by the engine's rig twin with every identity mode, so that the path-traced plates of bench/gt/
// and the scorer share one definition of the rig evaluation.
//   bench_gt_mesh --truth gt.json --out DIR [--rig RIG]
// Writes DIR/<actor>.vertices.f32 (float32, frames × vertices × 3, camera space in rig units, the truth's
// ok frames in order) and DIR/meshes.json naming the frames, the vertex count and the units.
#include <fstream>
#include <iostream>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/solution.h"
#include "support/report.h"

namespace facelab::bench {
namespace {
namespace fs = std::filesystem;

int run(int argc, char** argv) {
  const std::string truth_path = argument(argc, argv, "--truth", "");
  const fs::path out = argument(argc, argv, "--out", "");
  if (truth_path.empty() || out.empty())
    throw Error(ErrorKind::kUsage, "usage: bench_gt_mesh --truth gt.json --out DIR [--rig RIG]");
  const Solution truth = read_solution(truth_path);
  if (truth.actors.empty()) throw Error(ErrorKind::kValidation, "has no actors").file(truth_path).key("actors");
  const std::string rig_path =
      argument(argc, argv, "--rig", (fs::path(truth_path).parent_path() / truth.actors[0].rig).string());
  RigLoadOptions options;
  options.identity_modes = -1;
  const Rig rig = load_rig(rig_path, options);
  fs::create_directories(out);

  json::Value doc = {{"truth", truth_path}, {"rig", rig_path}, {"units", rig.units},
                     {"vertex_count", rig.vertex_count}, {"rig_hash", rig.content_hash}};
  doc["actors"] = json::Value::array();
  for (const SolvedActor& actor : truth.actors) {
    json::Value frames = json::Value::array();
    std::string bytes;
    for (const SolvedFrame& f : actor.frames) {
      if (f.status != FrameStatus::kOk) continue;
      RigCoefficients c;
      c.expressions.assign(rig.expression_count(), 0.0f);
      for (std::size_t i = 0; i < actor.expressions.size(); ++i) {
        const int k = rig.expression_index(actor.expressions[i]);
        if (k < 0)
          throw Error(ErrorKind::kValidation, "expression '" + actor.expressions[i] + "' is not in the rig")
              .file(truth_path).key("actors[" + actor.name + "].expressions");
        c.expressions[k] = static_cast<float>(f.weights[i]);
      }
      c.identity.assign(actor.identity.begin(), actor.identity.end());
      const RigEvaluation e = evaluate_rig_twin(rig, rig.identity_count(), c, *f.pose, truth.camera);
      bytes.append(reinterpret_cast<const char*>(e.camera_positions.data()), e.camera_positions.size() * sizeof(float));
      frames.push_back(f.frame);
    }
    const fs::path file = out / (actor.name + ".vertices.f32");
    write_file_atomic(file, bytes);
    doc["actors"].push_back({{"name", actor.name}, {"file", file.filename().string()}, {"frames", frames}});
  }
  write_file_atomic(out / "meshes.json", json::dump(doc));
  std::cout << "meshes of " << truth.actors.size() << " actor(s) written to " << out.string() << "\n";
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) { return facelab::bench::run_main("bench_gt_mesh", facelab::bench::run, argc, argv); }
