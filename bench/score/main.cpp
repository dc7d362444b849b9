// bench_score: scores solutions against ground truth (accuracy.h; docs/benchmarks.md says what each metric is).
//   bench_score --truth gt.json [--rig RIG] [--floors] [--seconds LABEL=S]... [--json FILE] LABEL=SOLUTION...
// Prints one table per actor (a row per solution, then the floors) and writes every figure, per frame and
// per face vertex, to --json.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "accuracy.h"
#include "facelab/error.h"
#include "facelab/file.h"
#include "support/report.h"

namespace facelab::bench {
namespace {
namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: bench_score --truth gt.json [--rig RIG] [--floors] [--seconds LABEL=S]... [--json FILE] LABEL=SOLUTION...\n"
    "  --truth FILE       ground truth (facelab.solution/1)\n"
    "  --rig RIG          the rig (default: the truth's first actor's rig), loaded with every identity mode\n"
    "  --floors           also score the floors: neutral at the true pose, mean identity, 50 identity modes\n"
    "  --seconds LABEL=S  seconds per frame that solution took (reported as s/frame)\n"
    "  --json FILE        write every figure (per frame and per face vertex too) to FILE\n";

std::pair<std::string, std::string> split_pair(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw Error(ErrorKind::kUsage, "'" + text + "': expected LABEL=VALUE\n" + kUsage);
  return {text.substr(0, eq), text.substr(eq + 1)};
}

std::string cell(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

void print_tables(const std::vector<Score>& scores) {
  if (scores.empty()) return;
  const std::vector<std::string> head = {"solution", "cover", "vtx mm", "p95", "align", "reproj px", "lmk px",
                                         "rot deg", "trans mm", "w MAE", "active", "jitter", "s/frame"};
  for (std::size_t a = 0; a < scores[0].actors.size(); ++a) {
    const ActorScore& first = scores[0].actors[a];
    std::cout << "== " << first.actor << " (" << first.truth_frames << " frames, truth: " << cell(first.active_truth, 1)
              << " active weights, jitter " << cell(first.jitter_truth_mm, 3) << " mm)\n";
    std::vector<std::vector<std::string>> rows = {head};
    for (const Score& s : scores) {
      const ActorScore& x = s.actors[a];
      rows.push_back({s.label, cell(100 * x.coverage, 0) + "%", cell(x.vertex_mm, 2), cell(x.vertex_p95_mm, 2),
                      cell(x.aligned_mm, 2), cell(x.reprojection_px, 2), cell(x.landmark_px, 2), cell(x.rotation_deg, 2),
                      cell(x.translation_mm, 2), cell(x.weight_mae, 3), cell(x.active, 1), cell(x.jitter_mm, 3),
                      s.seconds_per_frame ? cell(*s.seconds_per_frame, 2) : "-"});
    }
    std::vector<std::size_t> width(head.size(), 0);
    for (const auto& r : rows)
      for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
    for (const auto& r : rows) {
      for (std::size_t c = 0; c < r.size(); ++c) {
        const std::string pad(width[c] - r[c].size(), ' ');
        std::cout << (c ? "  " : "") << (c == 0 ? r[c] + pad : pad + r[c]);
      }
      std::cout << "\n";
    }
  }
}

int run(int argc, char** argv) {
  std::string truth_path, rig_path, json_path;
  bool floors = false;
  std::map<std::string, double> seconds;
  std::vector<std::pair<std::string, std::string>> solutions;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(ErrorKind::kUsage, arg + " needs a value\n" + kUsage);
      return argv[++i];
    };
    if (arg == "--truth") truth_path = value();
    else if (arg == "--rig") rig_path = value();
    else if (arg == "--json") json_path = value();
    else if (arg == "--floors") floors = true;
    else if (arg == "--seconds") {
      const auto [label, s] = split_pair(value());
      seconds[label] = std::stod(s);
    } else if (arg == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (arg.rfind("--", 0) == 0) throw Error(ErrorKind::kUsage, "unknown option " + arg + "\n" + kUsage);
    else solutions.push_back(split_pair(arg));
  }
  if (truth_path.empty()) throw Error(ErrorKind::kUsage, std::string("--truth is required\n") + kUsage);

  const Solution truth = read_solution(truth_path);
  if (rig_path.empty()) {
    if (truth.actors.empty()) throw Error(ErrorKind::kValidation, "has no actors").file(truth_path).key("actors");
    rig_path = (fs::path(truth_path).parent_path() / truth.actors[0].rig).string();
  }
  RigLoadOptions options;
  options.identity_modes = -1;
  const Rig rig = load_rig(rig_path, options);

  std::vector<Score> scores;
  for (const auto& [label, path] : solutions) {
    Score s = score_solution(rig, truth, read_solution(path), label);
    if (const auto it = seconds.find(label); it != seconds.end()) s.seconds_per_frame = it->second;
    scores.push_back(std::move(s));
  }
  if (floors) {
    scores.push_back(score_solution(rig, truth, neutral_at_true_pose(truth), "floor: neutral, true pose"));
    scores.push_back(score_solution(rig, truth, mean_identity(truth), "floor: mean identity"));
    const int modes = rig.identity_solver_modes > 0 ? rig.identity_solver_modes : 50;
    scores.push_back(score_solution(rig, truth, truncated_identity(truth, modes),
                                    "floor: " + std::to_string(modes) + " identity modes"));
  }
  print_tables(scores);

  if (!json_path.empty()) {
    json::Value doc = {{"format", "facelab.accuracy/1"}, {"truth", truth_path}, {"rig", rig_path},
                       {"machine", machine_description()}};
    doc["scores"] = json::Value::array();
    for (const Score& s : scores) {
      json::Value j = to_json(s, true);
      auto values = [](const std::vector<double>& v) {
        json::Value out = json::Value::array();
        for (double e : v) out.push_back(std::isfinite(e) ? json::Value(e) : json::Value(nullptr));
        return out;
      };
      for (std::size_t a = 0; a < s.actors.size(); ++a) {
        j["actors"][a]["vertex_error_mm"] = values(s.actors[a].vertex_error_mm);
        j["actors"][a]["aligned_error_mm"] = values(s.actors[a].aligned_error_mm);
      }
      doc["scores"].push_back(j);
    }
    write_file_atomic(json_path, json::dump(doc));
  }
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) { return facelab::bench::run_main("bench_score", facelab::bench::run, argc, argv); }
