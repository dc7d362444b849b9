// The solve policy: the default stages and terms, and the shot's `solve` section parsed over them
// (docs/formats.md "Solve policy").
#include <string>
#include <utility>
#include <vector>

#include "facelab/error.h"
#include "facelab/json.h"
#include "facelab/solve.h"

namespace facelab {

StageBlocks StageBlocks::parse(const json::Value& names, const std::string& file, const std::string& key) {
  if (!names.is_array()) throw Error(ErrorKind::kFormat, "expected an array of block names").file(file).key(key);
  StageBlocks b;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string name = names[i].is_string() ? names[i].get<std::string>() : "";
    if (name == "pose") b.pose = true;
    else if (name == "weights") b.weights = true;
    else if (name == "light") b.light = true;
    else if (name == "albedo") b.albedo = true;
    else if (name == "identity") b.identity = true;
    else if (name == "specular") b.specular = true;
    else
      throw Error(ErrorKind::kFormat, "expected pose, weights, light, albedo, identity or specular")
          .file(file).key(key + "[" + std::to_string(i) + "]");
  }
  return b;
}

std::string StageBlocks::text() const {
  std::string t;
  for (auto [on, name] : {std::pair{light, "light"}, {pose, "pose"}, {weights, "weights"}, {albedo, "albedo"},
                          {identity, "identity"}, {specular, "specular"}})
    if (on) t += (t.empty() ? "" : "+") + std::string(name);
  return t.empty() ? "nothing" : t;
}

SolvePolicy SolvePolicy::defaults() {
  SolvePolicy p;
  auto stage = [](const char* name, StageBlocks b, int iterations, std::vector<int> levels) {
    SolveStage s;
    s.name = name;
    s.blocks = b;
    s.iterations = iterations;
    s.levels = std::move(levels);
    return s;
  };
  StageBlocks light, light_pose, light_pose_weights, identity, albedo, all;
  light.light = true;
  light_pose = light;
  light_pose.pose = true;
  light_pose_weights = light_pose;
  light_pose_weights.weights = true;
  // An unknown actor's identity first, against the constant start albedo and with the pose held: freed together,
  // the per-vertex albedo paints the start geometry's misregistration into the face and holds the identity there,
  // and identity modes that mimic a turn of the head trade with the pose (a 50° profile under a key light came out
  // 3–5° off). Then the albedo with the identity held, then everything (docs/design.md §6, "Identity, pose held").
  identity = light;
  identity.weights = identity.identity = true;
  albedo = light_pose_weights;
  albedo.albedo = true;
  all = light_pose_weights;
  all.albedo = all.identity = true;
  p.stages = {stage("light", light, 3, {1}), stage("light+pose", light_pose, 4, {2, 1}),
              stage("light+pose+weights", light_pose_weights, 6, {2, 1, 0}),
              stage("identity", identity, 8, {2, 1, 0}), stage("albedo", albedo, 8, {1, 0}),
              stage("all", all, 8, {1, 0})};
  StageBlocks tracking = light_pose_weights;
  p.tracking = stage("tracking", tracking, 6, {1, 0});
  // Constants chosen on synthetic shots (640×480, tests/solve): the photometric weight is per 1000 residuals,
  // the landmarks' per point in units of sigma_px, so the image decides once it is close; at full size the
  // landmarks weigh a tenth, since there the detector's bias is larger than the image's (docs/formats.md).
  // The photometric Huber scale was chosen on the path-traced bench (docs/formats.md "Solve policy"), whose
  // plates this image model does not make.
  p.terms = json::Value::parse(R"({
    "photometric": {"weight": 1.0, "robust": {"kind": "huber", "scale": 0.02}},
    "landmarks": {"weight": 0.00005, "level_weights": [0.000005], "sigma_px": 3.0, "min_confidence": 0.3,
                  "robust": {"kind": "huber", "scale": 2.0}},
    "sparsity": {"weight": 0.007, "epsilon": 0.02},
    "priors": {"identity": 0.002, "light": 0.001, "light_change": 0.05},
    "temporal": {"pose": 2.0, "weights": 0.2}
  })");
  return p;
}

SolvePolicy SolvePolicy::parse(const json::Value& solve, const std::string& file) {
  SolvePolicy p = defaults();
  if (solve.is_null()) return p;
  const json::Object o(solve, file, "solve");
  o.warn_unknown({"keyframes", "max_samples", "face_levels_max_pixels", "stages", "tracking", "per_frame_light",
                  "key_light", "window", "window_iterations", "albedo", "check_gradients", "terms",
                  "checkpoint_every"});
  p.keyframes = o.get_or<int>("keyframes", p.keyframes);
  p.max_samples = o.get_or<int>("max_samples", p.max_samples);
  if (p.keyframes < 1) throw o.error("keyframes", "must be at least 1");
  if (p.max_samples < 100) throw o.error("max_samples", "must be at least 100");
  p.face_levels_max_pixels = o.get_or<int>("face_levels_max_pixels", p.face_levels_max_pixels);
  if (p.face_levels_max_pixels < 0) throw o.error("face_levels_max_pixels", "must not be negative (0: never)");
  const auto parse_stage = [&](const json::Object& s, SolveStage fallback) {
    s.warn_unknown({"name", "blocks", "iterations", "levels"});
    fallback.name = s.get_or<std::string>("name", fallback.name);
    if (s.has("blocks")) fallback.blocks = StageBlocks::parse(s.raw("blocks"), file, s.key_path("blocks"));
    // The albedo's update is read off the dense blocks' linearisation, which a stage without one never makes:
    // alone, the albedo would silently stay where it is.
    const StageBlocks& b = fallback.blocks;
    if (b.albedo && !b.light && !b.pose && !b.weights && !b.identity)
      throw s.error("blocks", "albedo needs a dense block beside it (light, pose, weights or identity)");
    fallback.iterations = s.get_or<int>("iterations", fallback.iterations);
    fallback.levels = s.get_or<std::vector<int>>("levels", fallback.levels);
    if (fallback.iterations < 0) throw s.error("iterations", "must not be negative");
    for (int l : fallback.levels)
      if (l < 0 || l > 6) throw s.error("levels", "pyramid levels are 0 (full size) to 6");
    return fallback;
  };
  if (o.has("stages")) {
    p.stages.clear();
    for (const json::Object& s : o.objects("stages")) p.stages.push_back(parse_stage(s, SolveStage{}));
  }
  if (auto t = o.optional_object("tracking")) p.tracking = parse_stage(*t, p.tracking);
  p.per_frame_light = o.get_or<bool>("per_frame_light", p.per_frame_light);
  p.key_light = o.get_or<bool>("key_light", p.key_light);
  p.window = o.get_or<int>("window", p.window);
  p.window_iterations = o.get_or<int>("window_iterations", p.window_iterations);
  if (p.window == 1 || p.window < 0) throw o.error("window", "0 (no windows) or at least 2 frames");
  if (auto a = o.optional_object("albedo")) {
    a->warn_unknown({"update", "smoothness", "symmetry", "adam_rate"});
    p.albedo_update = a->get_or<std::string>("update", p.albedo_update);
    if (p.albedo_update != "closed_form" && p.albedo_update != "adam")
      throw a->error("update", "expected closed_form or adam");
    p.albedo_smoothness = a->get_or<double>("smoothness", p.albedo_smoothness);
    p.albedo_symmetry = a->get_or<double>("symmetry", p.albedo_symmetry);
    p.adam_rate = a->get_or<double>("adam_rate", p.adam_rate);
  }
  p.check_gradients = o.get_or<bool>("check_gradients", p.check_gradients);
  p.checkpoint_every = o.get_or<int>("checkpoint_every", p.checkpoint_every);
  if (o.has("terms")) {
    const json::Value& terms = o.raw("terms");
    if (!terms.is_object()) throw o.error("terms", "expected an object of terms by plugin name");
    for (auto it = terms.begin(); it != terms.end(); ++it) {
      if (it.value().is_null()) {
        p.terms.erase(it.key());
        continue;
      }
      if (!it.value().is_object()) throw o.error("terms", "term '" + it.key() + "' needs an object (or null to drop it)");
      if (!p.terms.contains(it.key())) p.terms[it.key()] = json::Value::object();
      for (auto kv = it.value().begin(); kv != it.value().end(); ++kv) p.terms[it.key()][kv.key()] = kv.value();
    }
  }
  return p;
}

}  // namespace facelab
