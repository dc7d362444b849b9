// facelab_batch solve: the staged photometric solve of every actor of a shot (DESIGN.md §2, §6) into
// solution.json, with checkpoints after every stage and a resume.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "facelab/landmark_init.h"
#include "facelab/landmarks_file.h"
#include "facelab/log.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "facelab/solve.h"
#include "landmark_init_stage.h"

namespace facelab::cli {
namespace {
namespace fs = std::filesystem;

constexpr const char* kHelp = R"(usage: facelab_batch solve SHOT --out DIR [options]

Solves every actor of SHOT (facelab.shot/1) by the staged photometric solve of its `solve` policy
(docs/formats.md "Solve policy"; defaults work): the landmark init first, then on keyframes light ->
+pose -> +weights -> an unknown actor's identity (the pose held) -> the albedo -> all of them, every
other frame tracked from its neighbour, then overlapping windows refined with the temporal term. Writes
  DIR/solution.json            facelab.solution/1: per actor identity, albedo, shared light (and key light,
                               with the policy's key_light); per frame status, pose, weights, light, cost
                               (photometric RMS), landmark error
  DIR/<actor>.albedo.exr       the solved per-vertex albedo
  DIR/checkpoints/<actor>.*    the state after every stage and every N tracked frames (--resume)
  DIR/landmarks/               the landmarks and init.json, when the solve ran the landmark init itself
A progress line per tracked frame gives the ETA. A frame that fails keeps its init, is marked failed with
the reason, and the shot goes on.

options:
  --out DIR            output folder (created)
  --init FILE          the landmark init (facelab.solution/1 from 'landmarks --init'); default
                       DIR/landmarks/init.json, made by running 'landmarks SHOT --init' when missing
  --landmarks FILE     the landmarks the init came from (default: landmarks.json beside the init)
  --plugin NAME        the landmark plugin when the solve runs the init (default: the actors' own, else
                       mediapipe478, whose embedding 'rig calibrate-landmarks' makes)
  --frames A-B         inclusive plate frame range (default: the shot's frames)
  --actor NAME         solve this actor only
  --resume             continue from DIR/checkpoints where a killed run stopped
  --check-gradients    compare every term's gradient with finite differences on each stage's first
                       linearisation and log the blocks that disagree
  --albedo-update U    closed_form (default) or adam
  --no-windows         skip the window refinement

exit codes: 0 solved (frames may still be no_face or failed: see the log and solution.json),
            1 the job failed (the last log line says why), 2 the command line is wrong.
)";

std::string relative_to(const fs::path& path, const fs::path& folder) {
  return fs::absolute(path).lexically_normal().lexically_relative(fs::absolute(folder).lexically_normal()).string();
}

Light to_light(const ShLight& l) {
  Light out(9);
  for (int k = 0; k < 9; ++k) out[k] = {l[k][0], l[k][1], l[k][2]};
  return out;
}

ShLight from_light(const Light& l) {
  ShLight out{};
  for (int k = 0; k < 9 && k < static_cast<int>(l.size()); ++k)
    for (int c = 0; c < 3; ++c) out[k][c] = static_cast<float>(l[k][c]);
  return out;
}

// The solution of one actor's state (also what a checkpoint holds, with its stage beside it).
SolvedActor solved_actor(const ActorSpec& spec, const Rig& rig, const ActorState& state, const fs::path& folder,
                         const std::string& albedo_file) {
  SolvedActor a;
  a.name = spec.name;
  a.rig = relative_to(rig.source, folder);
  a.rig_hash = rig.content_hash;
  a.expressions = rig.expression_names;
  a.identity = state.identity;
  a.albedo = albedo_file;
  a.light = to_light(state.light);
  if (state.key.on()) a.key = state.key;
  a.specular = state.specular;
  for (const ActorFrame& f : state.frames) {
    SolvedFrame s;
    s.frame = f.frame;
    s.status = f.status;
    s.reason = f.reason;
    if (f.status == FrameStatus::kOk) {
      s.pose = f.pose;
      s.weights = f.weights;
      s.light = to_light(f.light);
      if (f.key.on()) s.key = f.key;
      s.cost = f.photometric_rms;
      s.landmark_error_px = f.landmark_error_px;
    }
    a.frames.push_back(std::move(s));
  }
  return a;
}

struct Checkpoint {
  fs::path solution, state;
};

Checkpoint checkpoint_files(const fs::path& out, const std::string& actor) {
  return {out / "checkpoints" / (actor + ".solution.json"), out / "checkpoints" / (actor + ".state.json")};
}

void write_checkpoint(const fs::path& out, const ActorSpec& spec, const Rig& rig, const ActorState& state) {
  const Checkpoint files = checkpoint_files(out, spec.name);
  fs::create_directories(files.solution.parent_path());
  const std::string albedo = spec.name + ".albedo.exr";
  write_vertex_albedo(files.solution.parent_path() / albedo, state.albedo);
  Solution solution;
  solution.actors.push_back(solved_actor(spec, rig, state, files.solution.parent_path(), albedo));
  write_solution(files.solution, solution);
  json::Value s = json::Value::object();
  s["format"] = "facelab.solve_checkpoint/1";
  s["stage"] = state.stage;
  s["keyframes"] = json::Value::array();
  for (int k : state.keyframes) s["keyframes"].push_back(state.frames[k].frame);
  s["tracked"] = json::Value::array();
  for (const ActorFrame& f : state.frames)
    if (f.tracked) s["tracked"].push_back(f.frame);
  write_file_atomic(files.state, json::dump(s));
}

// The state a checkpoint holds; nullopt when there is none.
std::optional<ActorState> read_checkpoint(const fs::path& out, const ActorSpec& spec, const Rig& rig) {
  const Checkpoint files = checkpoint_files(out, spec.name);
  if (!fs::exists(files.state) || !fs::exists(files.solution)) return std::nullopt;
  const json::Value s = json::parse_file(files.state);
  json::expect_format(s, files.state.string(), "facelab.solve_checkpoint", 1);
  const json::Object o(s, files.state.string());
  const Solution solution = read_solution(files.solution);
  const SolvedActor* a = solution.find_actor(spec.name);
  if (!a) throw Error(ErrorKind::kValidation, "the checkpoint has no actor " + spec.name).file(files.solution.string());
  ActorState state;
  state.stage = o.get<std::string>("stage");
  state.identity = a->identity;
  state.light = a->light ? from_light(*a->light) : ShLight{};
  state.key = a->key.value_or(KeyLight{});
  state.albedo = read_vertex_albedo(files.solution.parent_path() / a->albedo, rig.vertex_count);
  state.specular = a->specular;
  const auto keyframes = o.get<std::vector<int>>("keyframes");
  const auto tracked = o.get<std::vector<int>>("tracked");
  for (const SolvedFrame& f : a->frames) {
    ActorFrame af;
    af.frame = f.frame;
    af.status = f.status;
    af.reason = f.reason;
    if (f.pose) af.pose = *f.pose;
    af.weights = f.weights.empty() ? std::vector<double>(rig.expression_count(), 0.0) : f.weights;
    af.light = f.light ? from_light(*f.light) : state.light;
    af.key = f.key.value_or(state.key);
    af.tracked = std::find(tracked.begin(), tracked.end(), f.frame) != tracked.end();
    if (std::find(keyframes.begin(), keyframes.end(), f.frame) != keyframes.end())
      state.keyframes.push_back(static_cast<int>(state.frames.size()));
    state.frames.push_back(std::move(af));
  }
  return state;
}

// A first albedo: a mid skin tone on every vertex (the keyframe stages solve it).
std::vector<float> default_albedo(const Rig& rig) {
  std::vector<float> a(3 * std::size_t(rig.vertex_count));
  for (int v = 0; v < rig.vertex_count; ++v) {
    a[3 * v] = 0.55f;
    a[3 * v + 1] = 0.40f;
    a[3 * v + 2] = 0.33f;
  }
  return a;
}

std::string eta_text(double seconds) {
  std::ostringstream s;
  const int total = static_cast<int>(std::lround(seconds));
  s << total / 60 << "m" << std::setw(2) << std::setfill('0') << total % 60 << "s";
  return s.str();
}

}  // namespace

int run_solve(const std::vector<std::string>& args, const GlobalOptions& global) {
  const Arguments a(args, {"out", "init", "landmarks", "frames", "actor", "albedo-update", "plugin"},
                    {"help", "resume", "check-gradients", "no-windows"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const std::string shot_file = a.one_positional("SHOT");
  const auto out_arg = a.value("out");
  if (!out_arg) throw Error(ErrorKind::kUsage, "solve needs --out DIR (see 'solve --help')");
  const fs::path out = *out_arg;
  const Shot shot = read_shot(shot_file);
  SolvePolicy policy = SolvePolicy::parse(shot.solve, shot.file.string());
  if (a.flag("check-gradients")) policy.check_gradients = true;
  if (auto u = a.value("albedo-update")) {
    if (*u != "closed_form" && *u != "adam") throw Error(ErrorKind::kUsage, "--albedo-update: closed_form or adam");
    policy.albedo_update = *u;
  }
  if (a.flag("no-windows")) policy.window = 0;
  const std::array<int, 2> frames = a.frame_range("frames").value_or(shot.frames);
  if (frames[0] < shot.frames[0] || frames[1] > shot.frames[1])
    throw Error(ErrorKind::kUsage, "--frames " + std::to_string(frames[0]) + "-" + std::to_string(frames[1]) +
                                       " is outside the shot's " + std::to_string(shot.frames[0]) + "-" +
                                       std::to_string(shot.frames[1]));
  const auto only = a.value("actor");
  if (only) shot.actor(*only);  // names the shot's actors when it has no such one
  fs::create_directories(out);

  // The landmark init: given, or made here by the landmarks command.
  fs::path init_file = a.value_or("init", (out / "landmarks" / "init.json").string());
  if (!a.value("init") && !fs::exists(init_file)) {
    log::info("solve: no landmark init yet; running 'landmarks ", shot_file, " --init' into ",
              (out / "landmarks").string());
    // The detector: --plugin, else the actors' own, else the default policy's built-in.
    std::string plugin = a.value_or("plugin", "");
    for (const ActorSpec& spec : shot.actors)
      if (plugin.empty() && !spec.landmark_plugin.empty()) plugin = spec.landmark_plugin;
    if (plugin.empty()) plugin = "mediapipe478";
    std::vector<std::string> landmarks_args{shot_file,  "--out",  (out / "landmarks").string(), "--init",
                                            "--no-overlays", "--plugin", plugin};
    if (const int code = run_landmarks(landmarks_args, global); code != kExitOk) return code;
  }
  const Solution init = read_solution(init_file);
  const fs::path landmarks_file = a.value_or("landmarks", (fs::path(init_file).parent_path() / "landmarks.json").string());
  std::optional<LandmarkFile> landmarks;
  if (fs::exists(landmarks_file)) landmarks = read_landmarks_file(landmarks_file);
  else log::warning("solve: no landmarks at ", landmarks_file, "; the landmarks term has nothing to compare");

  compute::Context context(global.device);
  const PluginHost plugins;
  Plates plates(shot.plates);

  // The other actors, placed by the init: their pixels in front of an actor never give it a sample.
  struct Occluder {
    const SolvedActor* init = nullptr;
    std::unique_ptr<Rig> rig;
    std::unique_ptr<RigRenderer> renderer;
  };
  std::vector<Occluder> occluders;
  if (shot.actors.size() > 1)
    for (const ActorSpec& spec : shot.actors) {
      Occluder o;
      o.init = init.find_actor(spec.name);
      if (!o.init) continue;
      RigLoadOptions load;
      load.identity_modes = static_cast<int>(o.init->identity.size());
      o.rig = std::make_unique<Rig>(load_rig(spec.rig, load));
      o.renderer = std::make_unique<RigRenderer>(context, *o.rig, load.identity_modes,
                                                 std::vector<float>(3 * std::size_t(o.rig->vertex_count), 0.5f));
      occluders.push_back(std::move(o));
    }
  const auto occluder_depth = [&](const std::string& actor, int frame) {
    std::vector<float> depth(std::size_t(shot.camera.width) * shot.camera.height, std::numeric_limits<float>::infinity());
    for (Occluder& o : occluders) {
      if (o.init->name == actor) continue;
      const SolvedFrame* f = o.init->find_frame(frame);
      if (!f || f->status != FrameStatus::kOk || !f->pose) continue;
      RigCoefficients c;
      c.expressions.assign(f->weights.begin(), f->weights.end());
      c.identity.assign(o.init->identity.begin(), o.init->identity.end());
      o.renderer->render(c, *f->pose, shot.camera, constant_light(1, 1, 1), 0.0f);  // its depth alone
      const VisibilityBuffer& v = o.renderer->visibility();
      for (int y = v.region.y0; y < v.region.y1; ++y)
        for (int x = v.region.x0; x < v.region.x1; ++x) {
          const std::size_t i = std::size_t(y - v.region.y0) * v.region.width() + (x - v.region.x0);
          if (v.triangle[i] < 0) continue;
          float& d = depth[std::size_t(y) * shot.camera.width + x];
          d = std::min(d, v.depth[i]);
        }
    }
    return depth;
  };

  Solution solution;
  solution.shot = relative_to(shot.file, out);
  solution.camera = shot.camera;
  int failed_frames = 0, ok_frames = 0;
  for (const ActorSpec& spec : shot.actors) {
    if (only && spec.name != *only) continue;
    const SolvedActor* start = init.find_actor(spec.name);
    if (!start) throw Error(ErrorKind::kValidation, "the init has no actor " + spec.name).file(init_file.string());
    const Rig all = load_rig(spec.rig);
    RigLoadOptions load;
    // A known identity keeps every mode the init gave it.
    load.identity_modes = all.solve_identity_modes(spec.identity != "unknown" ? start->identity.size() : 0);
    const Rig rig = load.identity_modes == all.identity_count() ? all : load_rig(spec.rig, load);
    if (start->expressions != rig.expression_names)
      throw Error(ErrorKind::kValidation, "the init's expressions are not the rig's").file(init_file.string())
          .key("actors." + spec.name + ".expressions");

    ActorState state;
    bool known_albedo = false;
    std::optional<ActorState> resumed;
    if (a.flag("resume")) resumed = read_checkpoint(out, spec, rig);
    if (resumed) {
      state = std::move(*resumed);
      log::info("solve: ", spec.name, ": resuming after stage ", state.stage);
    } else {
      state.identity.assign(load.identity_modes, 0.0);
      for (std::size_t k = 0; k < start->identity.size() && k < state.identity.size(); ++k)
        state.identity[k] = start->identity[k];
      state.albedo = default_albedo(rig);
      state.light = constant_light(1.0f, 1.0f, 1.0f);
      state.specular = spec.specular;
      if (spec.identity != "unknown" && spec.identity != "rig") {
        const Solution known = read_solution(spec.identity);
        if (const SolvedActor* k = known.find_actor(spec.name); k && !k->albedo.empty()) {
          state.albedo = read_vertex_albedo(fs::path(spec.identity).parent_path() / k->albedo, rig.vertex_count);
          known_albedo = true;
        }
      }
      for (int f = frames[0]; f <= frames[1]; ++f) {
        ActorFrame af;
        af.frame = f;
        af.weights.assign(rig.expression_count(), 0.0);
        af.light = state.light;
        if (const SolvedFrame* s = start->find_frame(f)) {
          af.status = s->status;
          af.reason = s->reason;
          if (s->pose) af.pose = *s->pose;
          if (!s->weights.empty()) af.weights = s->weights;
          af.landmark_error_px = s->landmark_error_px.value_or(0);
        } else {
          af.reason = "not in the init";
        }
        state.frames.push_back(std::move(af));
      }
    }

    ActorInputs inputs;
    inputs.rig = &rig;
    inputs.camera = shot.camera;
    inputs.solve_identity = spec.identity == "unknown";
    inputs.solve_albedo = !known_albedo && !(resumed && spec.identity != "unknown" && spec.identity != "rig");
    inputs.plate = [&plates](int frame) -> const Image& { return plates.frame(frame); };
    if (!occluders.empty()) inputs.occluders = [&, name = spec.name](int frame) { return occluder_depth(name, frame); };
    std::unique_ptr<LandmarkInitializer> initializer;
    if (landmarks) {
      const LandmarkDetectorInfo& detector = plugins.landmark_detector(landmarks->producer.plugin);
      LandmarkInitOptions options;
      options.identity_modes = load.identity_modes;
      initializer = std::make_unique<LandmarkInitializer>(
          rig, shot.camera, choose_correspondence(rig, detector, landmarks->producer.model_sha256, std::nullopt), options);
      initializer->set_identity(state.identity);
      const std::vector<LandmarkObservation> all_observations = observations_of(*landmarks, spec.name);
      for (const ActorFrame& f : state.frames) {
        LandmarkObservation o;
        o.frame = f.frame;
        for (const auto& candidate : all_observations)
          if (candidate.frame == f.frame) o = candidate;
        inputs.observations.push_back(std::move(o));
      }
      inputs.landmarks = initializer.get();
    }

    ActorSolver solver(context, plugins, policy, inputs);
    const ActorState initial = state;
    // The rate from the frames tracked so far: the first call starts the clock (the keyframes came before).
    std::chrono::steady_clock::time_point first_frame;
    const auto progress = [&](int done, int total) {
      const auto now = std::chrono::steady_clock::now();
      if (done == 1) first_frame = now;
      std::cout << "solve: " << spec.name << ": tracked " << done << "/" << total << " frames";
      if (done > 1) {
        const double rate = std::chrono::duration<double>(now - first_frame).count() / (done - 1);
        std::cout << ", " << std::fixed << std::setprecision(2) << rate << " s/frame, ETA "
                  << eta_text(rate * (total - done)) << std::defaultfloat;
      }
      std::cout << std::endl;
    };
    const std::vector<StageReport> reports =
        solver.run(state, progress, [&](const ActorState& s) { write_checkpoint(out, spec, rig, s); });
    for (const StageReport& r : reports) {
      std::cout << "  " << spec.name << ": " << std::left << std::setw(30) << r.name << std::right << " cost at "
                << r.level_costs() << ", " << r.iterations << " iterations, " << std::setprecision(3) << r.seconds
                << " s\n";
      for (const std::string& line : r.gradient_checks) std::cout << "    gradient check: " << line << "\n";
    }
    // How much the solve explains beyond the landmark init: the photometric RMS in the face of the init's pose
    // and weights, seen with the solved identity, albedo and light, against the solve's.
    ActorState init_geometry = state;
    double rms_init = 0, rms_solve = 0;
    int measured = 0;
    for (std::size_t i = 0; i < state.frames.size(); ++i) {
      if (state.frames[i].status != FrameStatus::kOk || initial.frames[i].status != FrameStatus::kOk) continue;
      init_geometry.frames[i].pose = initial.frames[i].pose;
      init_geometry.frames[i].weights = initial.frames[i].weights;
      rms_init += solver.photometric_rms(init_geometry, static_cast<int>(i));
      rms_solve += state.frames[i].photometric_rms;
      ++measured;
    }
    if (measured > 0)
      std::cout << "  " << spec.name << ": photometric RMS in the face over " << measured << " frames: landmark init "
                << std::setprecision(4) << rms_init / measured << ", solve " << rms_solve / measured << " (ratio "
                << std::setprecision(3) << rms_solve / rms_init << ")\n";
    const std::string albedo = spec.name + ".albedo.exr";
    write_vertex_albedo(out / albedo, state.albedo);
    solution.actors.push_back(solved_actor(spec, rig, state, out, albedo));
    for (const ActorFrame& f : state.frames) {
      ok_frames += f.status == FrameStatus::kOk;
      failed_frames += f.status == FrameStatus::kFailed;
    }
  }
  write_solution(out / "solution.json", solution);
  std::cout << "solved " << ok_frames << " (actor, frame) pairs";
  if (failed_frames) std::cout << ", " << failed_frames << " failed (see solution.json)";
  std::cout << " into " << (out / "solution.json").string() << "\n";
  return kExitOk;
}

}  // namespace facelab::cli
