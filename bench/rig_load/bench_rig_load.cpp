// bench_rig_load: loading the ICT rig (neutral + 53 expressions + 100 identity modes) by parsing its OBJs
// and from the compiled cache, with where a parse spends its time, and OpenMesh's OBJ reader on the
// neutral alone for comparison. The OBJs are read from the page cache (warm), as on a farm node.
//   bench_rig_load [--rig rig.json] [--out DIR]     (set FACELAB_CACHE to a scratch folder)
// Target: a cached load under 0.3 s.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/rig.h"
#include "support/report.h"

namespace facelab::bench {
namespace {
namespace fs = std::filesystem;

constexpr int kParseRuns = 3;
constexpr int kCachedRuns = 5;
constexpr double kCachedTargetMs = 300;

json::Value timing_row(const std::string& name, const Timing& t) {
  return {{"case", name}, {"median_ms", t.median_ms}, {"min_ms", t.min_ms}, {"runs", t.runs}};
}

double openmesh_neutral_ms(const fs::path& neutral) {
  OpenMesh::PolyMesh_ArrayKernelT<> mesh;
  mesh.request_halfedge_texcoords2D();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::FaceTexCoord;
  const Stopwatch watch;
  if (!OpenMesh::IO::read_mesh(mesh, neutral.string(), options))
    throw Error(ErrorKind::kIo, "OpenMesh could not read the neutral").file(neutral.string());
  return watch.elapsed_ms();
}

int run(int argc, char** argv) {
  const fs::path rig_json = argument(argc, argv, "--rig", "assets/ict-facekit/rig.json");
  const double load_at_start = load_average();

  // Parse (cache off), repeated; the split is that of the median run.
  std::vector<RigLoadTimings> parses(kParseRuns);
  std::vector<double> parse_ms;
  RigLoadOptions parse_only;
  parse_only.use_cache = false;
  Rig rig;
  for (RigLoadTimings& t : parses) {
    rig = load_rig(rig_json, parse_only, &t);
    parse_ms.push_back(t.total_ms);
  }
  std::sort(parses.begin(), parses.end(),
            [](const RigLoadTimings& a, const RigLoadTimings& b) { return a.total_ms < b.total_ms; });
  const RigLoadTimings& split = parses[parses.size() / 2];

  // First load on a cold cache: parse and write the entry.
  const fs::path entry = rig_cache_path(rig_json);
  fs::remove(entry);
  RigLoadTimings first;
  load_rig(rig_json, {}, &first);
  if (first.from_cache)
    throw Error(ErrorKind::kInternal, "the cache entry survived its removal").file(entry.string());

  std::vector<double> cached_ms, entry_ms;
  for (int run = 0; run < kCachedRuns; ++run) {
    RigLoadTimings cached;
    load_rig(rig_json, {}, &cached);
    if (!cached.from_cache) throw Error(ErrorKind::kInternal, "a load after compiling missed the cache");
    cached_ms.push_back(cached.total_ms);
    entry_ms.push_back(cached.cache_ms);
  }
  const Timing cached_timing = summarise(cached_ms);

  const double openmesh_ms =
      openmesh_neutral_ms(rig_json.parent_path() / "FaceXModel" / "generic_neutral_mesh.obj");

  Report report("rig_load");
  report.set("rig", {{"path", rig_json.string()},
                     {"vertices", rig.vertex_count},
                     {"faces", rig.face_count},
                     {"expressions", rig.expression_count()},
                     {"identity_modes", rig.identity_count()},
                     {"cache_entry_bytes", fs::file_size(entry)}});
  report.set("load_average_1min_at_start", load_at_start);
  report.set("target", "cached load < 0.3 s");
  report.set("target_met", cached_timing.median_ms < kCachedTargetMs);
  report.set("first_load_split_ms", {{"rig_json_and_cache_key", split.description_ms},
                                     {"neutral_own_parser", split.neutral_ms},
                                     {"neutral_openmesh_manifold_check", split.topology_check_ms},
                                     {"targets_parallel", split.targets_ms},
                                     {"hashes", split.hashes_ms},
                                     {"total", split.total_ms}});
  report.set("notes",
             "OBJs warm in the page cache. The neutral is parsed by the rig's own reader (OpenMesh's "
             "OBJ reader loses vt ids and may renumber non-manifold faces); OpenMesh builds the "
             "halfedge mesh only to check manifoldness. 'openmesh read_mesh' is OpenMesh's OBJ reader "
             "on the neutral alone, for comparison.");
  report.add_row(timing_row("parse (cache off)", summarise(parse_ms)));
  report.add_row(timing_row("first load (parse + write cache)", summarise({first.total_ms})));
  report.add_row(timing_row("cached load", cached_timing));
  report.add_row(timing_row("cached load: reading the entry", summarise(entry_ms)));
  report.add_row(timing_row("openmesh read_mesh (neutral only)", summarise({openmesh_ms})));
  report.print_table({"case", "median_ms", "min_ms", "runs"});
  std::cout << "first-load split (ms): rig.json + key " << split.description_ms << ", neutral "
            << split.neutral_ms << ", OpenMesh check " << split.topology_check_ms << ", targets "
            << split.targets_ms << ", hashes " << split.hashes_ms << "\n"
            << "target cached load < 0.3 s: "
            << (cached_timing.median_ms < kCachedTargetMs ? "met" : "NOT met") << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_rig_load", facelab::bench::run, argc, argv);
}
