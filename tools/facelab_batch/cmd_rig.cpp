#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"
#include "facelab/landmark_embedding.h"
#include "facelab/log.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/shot.h"

namespace facelab::cli {
namespace fs = std::filesystem;

namespace {

constexpr const char* kHelp = R"(usage: facelab_batch rig <info|compile|eval|calibrate-landmarks> ...

  rig info RIG [--json]
      Loads RIG (rig.json, facelab.rig/1) and prints its vertices, topology, expressions, identity modes,
      landmark sets, regions, hashes and where its compiled cache lives.

  rig compile RIG [--identity-modes N]
      Parses every OBJ of RIG and writes the compiled binary cache (under $FACELAB_CACHE/rigs), so that
      later loads skip the OBJs. Loads do this by themselves on a cache miss; compile forces it.
      --identity-modes N   compile only the first N identity modes (default: all)

  rig eval RIG|--shot SHOT [--out DIR] [--random SEED] [--identity-modes N] [--runs N]
      Evaluates the rig on the OpenCL device (vertices = neutral + identity + expressions, camera space,
      projection) and checks it against the C++ twin. With --shot, every actor's rig is placed in its
      hint box on the hint frame; without, the rig is centred in a 640x480 view with a 40 degree lens.
      --out DIR            write <actor>.png (the plate with the projected mesh and iBUG-68 landmarks) and
                           <actor>.rig_eval.json (pose, intrinsics, projected landmarks) into DIR
      --random SEED        random weights w ~ U[0,1] and identity a ~ N(0, stddev) instead of the neutral
      --identity-modes N   identity modes to evaluate (default: the rig's solver_modes)
      --runs N             evaluations to time (default 10)

  rig calibrate-landmarks RIG --plugin NAME [--renders N] [--yaw-range DEG] [--seed S] [--out FILE]
      Learns where the landmarks of detector plugin NAME sit on RIG (facelab.landmark_embedding/1): renders
      the rig over random poses (yaw +-40, pitch +-15 degrees), expressions and identities at 640x480, runs
      the detector on each render and fits per landmark a surface point, or a jaw contour pick for outline
      points, then refits the surface points every 20 degrees of yaw. Then reports, per landmark group, how
      far the detections on other (held-out) renders land from the embedded points.
      --plugin NAME        the landmark detector (facelab_batch plugins lists them)
      --renders N          calibration renders (default 200; a quarter as many are held out)
      --yaw-range DEG      head yaw of the renders within +-DEG (default 40, below 90): raise it (e.g. 65,
                           with more renders) for shots with profiles, which beyond it take the points
                           refitted at its edge
      --seed S             the renders' random seed (default 1; the held-out renders use S + 1)
      --out FILE           where to write it (default: $FACELAB_CACHE/landmarks/, keyed by the rig's
                           topology hash, the plugin and its model)
)";

void print_rig(const Rig& rig, const RigLoadOptions& options) {
  std::cout << "rig          " << rig.name << "  (" << rig.source.string() << ")\n"
            << "units        " << rig.units << "\n"
            << "vertices     " << rig.vertex_count << "\n"
            << "faces        " << rig.face_count << " (" << rig.triangle_count() << " triangles, "
            << rig.uvs.size() / 2 << " uvs)\n"
            << "expressions  " << rig.expression_count() << "\n"
            << "identity     " << rig.identity_count() << " modes, stddev " << rig.identity_weight_stddev
            << ", solver uses " << rig.identity_solver_modes << "\n"
            << "landmarks   ";
  for (const auto& [name, ids] : rig.landmarks) std::cout << " " << name << " (" << ids.size() << ")";
  std::cout << "\nregions     ";
  for (const auto& [name, region] : rig.regions) std::cout << " " << name;
  std::cout << "\ncontours    ";
  for (const auto& [name, lists] : rig.contours) std::cout << " " << name << " (" << lists.size() << ")";
  std::cout << "\ntopology     " << rig.topology_hash << "\n"
            << "rig_hash     " << rig.content_hash << "\n"
            << "cache        " << rig_cache_path(rig.source, options).string() << "\n";
}

json::Value rig_json(const Rig& rig, const RigLoadOptions& options) {
  json::Value landmarks, regions;
  for (const auto& [name, ids] : rig.landmarks) landmarks[name] = ids.size();
  for (const auto& [name, r] : rig.regions)
    regions[name] = {{"vertices", {r.first_vertex, r.last_vertex}}, {"faces", {r.first_face, r.last_face}}};
  return {{"name", rig.name}, {"source", rig.source.string()}, {"units", rig.units},
          {"vertices", rig.vertex_count}, {"faces", rig.face_count}, {"triangles", rig.triangle_count()},
          {"expressions", rig.expression_names}, {"identity_modes", rig.identity_count()},
          {"identity_weight_stddev", rig.identity_weight_stddev},
          {"solver_modes", rig.identity_solver_modes}, {"landmarks", landmarks}, {"regions", regions},
          {"topology_hash", rig.topology_hash}, {"rig_hash", rig.content_hash},
          {"cache", rig_cache_path(rig.source, options).string()}};
}

RigLoadOptions load_options(const Arguments& a) {
  RigLoadOptions options;
  options.identity_modes = a.int_or("identity-modes", -1);
  return options;
}

// Where the rig sits for `rig eval`: no rotation, and a translation that puts the bounding box of the
// iBUG-68 landmarks (brows to chin) over `box` — the box a face detector or the shot's hint gives.
Pose pose_in_box(const Rig& rig, const Intrinsics& camera, const std::array<double, 4>& box) {
  const auto it = rig.landmarks.find("ibug68");
  if (it == rig.landmarks.end())
    throw Error(ErrorKind::kValidation, "the rig has no ibug68 landmark set to place it with")
        .file(rig.source.string()).key("landmarks");
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (int v : it->second)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], double(rig.neutral[v * 3 + c]));
      hi[c] = std::max(hi[c], double(rig.neutral[v * 3 + c]));
    }
  const double depth = camera.fy * (hi[1] - lo[1]) / (box[3] - box[1]);
  const double u = 0.5 * (box[0] + box[2]), v = 0.5 * (box[1] + box[3]);
  const Vec3 centre_rig{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), hi[2]};
  Pose pose;
  const Vec3 centre_cam = pose.to_camera(centre_rig);  // with t = 0: R₀ applied only
  pose.translation = {depth * (u - camera.cx) / camera.fx - centre_cam[0],
                      depth * (v - camera.cy) / camera.fy - centre_cam[1], depth - centre_cam[2]};
  return pose;
}

RigCoefficients coefficients_for(const Rig& rig, int identity_modes, std::optional<int> seed) {
  RigCoefficients c;
  c.expressions.assign(rig.expression_count(), 0.0f);
  c.identity.assign(identity_modes, 0.0f);
  if (seed) {
    std::mt19937 rng(static_cast<unsigned>(*seed));
    std::uniform_real_distribution<float> weight(0.0f, 1.0f);
    std::normal_distribution<float> mode(0.0f, rig.identity_weight_stddev);
    for (auto& w : c.expressions) w = weight(rng);
    for (auto& a : c.identity) a = mode(rng);
  }
  return c;
}

struct Comparison {
  double max_cm = 0, max_px = 0;
};

Comparison compare(const RigEvaluation& device, const RigEvaluation& twin) {
  Comparison c;
  for (std::size_t i = 0; i < device.rig_positions.size(); ++i)
    c.max_cm = std::max(c.max_cm, double(std::abs(device.rig_positions[i] - twin.rig_positions[i])));
  for (std::size_t i = 0; i < device.pixels.size(); ++i)
    c.max_px = std::max(c.max_px, double(std::abs(device.pixels[i] - twin.pixels[i])));
  return c;
}

void write_overlay(const fs::path& path, std::vector<std::uint8_t> srgb, int width, int height,
                   const Rig& rig, const RigEvaluation& result, const std::optional<ActorHint>& hint) {
  cv::Mat plate(height, width, CV_8UC3, srgb.data());
  cv::Mat bgr;
  cv::cvtColor(plate, bgr, cv::COLOR_RGB2BGR);
  // Small plates are enlarged so a reviewer can see individual landmarks.
  const int scale = std::max(1, 720 / std::max(width, 1));
  cv::resize(bgr, bgr, cv::Size(width * scale, height * scale), 0, 0, cv::INTER_CUBIC);
  // Continuous pixel coordinates (DESIGN.md §4: pixel centres at +0.5) to OpenCV's, whose integer
  // coordinates are pixel centres, in the enlarged image and with 4 fractional bits (drawing shift 4).
  constexpr int kShift = 4;
  auto at = [&](double u, double v) {
    return cv::Point(int(std::lround((u * scale - 0.5) * (1 << kShift))),
                     int(std::lround((v * scale - 0.5) * (1 << kShift))));
  };
  const RigRegion& face = rig.region("face");
  for (int v = face.first_vertex; v <= face.last_vertex; v += 7)
    cv::circle(bgr, at(result.pixels[v * 2], result.pixels[v * 2 + 1]), 1, {200, 160, 60}, -1,
               cv::LINE_AA, kShift);
  for (int v : rig.landmarks.at("ibug68")) {
    const auto p = at(result.pixels[v * 2], result.pixels[v * 2 + 1]);
    cv::drawMarker(bgr, cv::Point(p.x >> kShift, p.y >> kShift), {60, 230, 60}, cv::MARKER_CROSS, 9, 1,
                   cv::LINE_AA);
  }
  if (hint) cv::rectangle(bgr, at(hint->box[0], hint->box[1]), at(hint->box[2], hint->box[3]),
                          {40, 40, 230}, 1, cv::LINE_AA, kShift);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(ErrorKind::kIo, "PNG encoding failed").file(path.string());
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

json::Value eval_report(const std::string& actor, const Rig& rig, const Pose& pose, const Intrinsics& k,
                        const RigEvaluation& result) {
  json::Value points = json::Value::array();
  for (int v : rig.landmarks.at("ibug68")) points.push_back({result.pixels[v * 2], result.pixels[v * 2 + 1]});
  return {{"format", "facelab.rig_eval/1"}, {"actor", actor}, {"rig", rig.source.string()},
          {"rig_hash", rig.content_hash},
          {"pose", {{"rotation", pose.rotation}, {"translation", pose.translation}}},
          {"camera", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", k.width},
                      {"height", k.height}}},
          {"landmarks", {{"layout", "ibug68"}, {"points", points}}}};
}

// One actor's evaluation: device vs twin, timing, optional overlay. Returns false when they disagree.
bool evaluate_actor(compute::Context& context, const std::string& actor, const Rig& rig, int identity_modes,
                    const Intrinsics& camera, const Pose& pose, const Arguments& a, Plates* plates,
                    const std::optional<ActorHint>& hint) {
  const std::optional<int> seed = a.value("random") ? std::optional<int>(a.int_or("random", 0)) : std::nullopt;
  const RigCoefficients coefficients = coefficients_for(rig, identity_modes, seed);
  RigEvaluator evaluator(context, rig, identity_modes);
  const int runs = std::max(1, a.int_or("runs", 10));
  std::vector<double> kernel_ms;
  for (int i = 0; i < runs; ++i) {
    evaluator.evaluate(coefficients, pose, camera);
    kernel_ms.push_back(evaluator.last_kernel_ms());
  }
  const RigEvaluation device = evaluator.read();
  const auto start = std::chrono::steady_clock::now();
  const RigEvaluation twin = evaluate_rig_twin(rig, identity_modes, coefficients, pose, camera);
  const double twin_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::sort(kernel_ms.begin(), kernel_ms.end());
  const Comparison diff = compare(device, twin);
  // The tolerances of the rig-kernel test (tests/render): what float reordering on a device may cost.
  const bool agree = diff.max_cm <= 1e-4 && diff.max_px <= 1e-3;
  std::cout << std::setprecision(4) << "actor " << actor << ": " << rig.vertex_count << " vertices x ("
            << rig.expression_count() << " + " << identity_modes << ") shapes on "
            << context.device().name << "\n"
            << "  kernel " << kernel_ms[kernel_ms.size() / 2] << " ms (median of " << runs << "), twin "
            << twin_ms << " ms\n"
            << "  device vs twin: max " << diff.max_cm << " " << rig.units << ", " << diff.max_px << " px  "
            << (agree ? "(agree)" : "(DISAGREE)") << "\n";
  if (const auto out = a.value("out")) {
    const fs::path dir(*out);
    write_file_atomic(dir / (actor + ".rig_eval.json"), json::dump(eval_report(actor, rig, pose, camera, device)));
    if (plates) {
      const int frame = hint ? hint->frame : plates->first_frame();
      write_overlay(dir / (actor + ".png"), plates->frame_srgb8(frame), plates->width(), plates->height(), rig,
                    device, hint);
      std::cout << "  wrote " << (dir / (actor + ".png")).string() << " (frame " << frame << ")\n";
    }
    std::cout << "  wrote " << (dir / (actor + ".rig_eval.json")).string() << "\n";
  }
  return agree;
}

int run_eval(const Arguments& a, const GlobalOptions& global) {
  compute::Context context(global.device);
  bool agree = true;
  if (const auto shot_path = a.value("shot")) {
    if (!a.positional().empty()) throw Error(ErrorKind::kUsage, "give either RIG or --shot SHOT, not both");
    const Shot shot = read_shot(*shot_path);
    Plates plates(shot.plates);
    for (const auto& actor : shot.actors) {
      const Rig rig = load_rig(actor.rig);
      const int modes = a.int_or("identity-modes", rig.identity_solver_modes);
      const ActorHint hint = actor.hint.value_or(
          ActorHint{shot.frames[0], {0.3 * shot.camera.width, 0.2 * shot.camera.height,
                                     0.7 * shot.camera.width, 0.8 * shot.camera.height}});
      const Pose pose = pose_in_box(rig, shot.camera, hint.box);
      agree = evaluate_actor(context, actor.name, rig, modes, shot.camera, pose, a, &plates, hint) && agree;
    }
  } else {
    const Rig rig = load_rig(a.one_positional("RIG"), load_options(a));
    const int modes = a.int_or("identity-modes", rig.identity_solver_modes);
    const Intrinsics camera = Intrinsics::from_fov_y(40.0, 640, 480);
    const Pose pose = pose_in_box(rig, camera, {240, 144, 400, 336});
    agree = evaluate_actor(context, rig.name, rig, modes, camera, pose, a, nullptr, std::nullopt);
  }
  if (!agree) log::error("the device disagrees with the C++ twin beyond 1e-4 cm / 1e-3 px");
  return agree ? kExitOk : kExitError;
}

int run_calibrate_landmarks(const Arguments& a, const GlobalOptions& global) {
  const auto plugin = a.value("plugin");
  if (!plugin) throw Error(ErrorKind::kUsage, "calibrate-landmarks needs --plugin NAME");
  CalibrationOptions calibration;
  calibration.views.count = a.int_or("renders", 200);
  calibration.views.yaw_range_deg = a.number_or("yaw-range", calibration.views.yaw_range_deg);
  if (!(calibration.views.yaw_range_deg >= 0 && calibration.views.yaw_range_deg < 90))
    throw Error(ErrorKind::kUsage, "--yaw-range must lie in [0, 90) degrees");
  calibration.views.seed = static_cast<std::uint64_t>(a.int_or("seed", 1));
  RigLoadOptions options;
  options.identity_modes = -1;
  const Rig rig = load_rig(a.one_positional("RIG"), options);
  compute::Context context(global.device);
  const PluginHost host;
  LandmarkDetector detector(host, *plugin);

  calibration.views.identity_modes = std::min(50, rig.identity_count());
  calibration.progress = [](int done, int total) {
    if (done % 10 == 0 || done == total) log::info("calibrate-landmarks: render ", done, "/", total);
  };
  const LandmarkEmbedding embedding = calibrate_landmark_embedding(context, rig, detector, calibration);
  const fs::path out = a.value("out") ? fs::path(*a.value("out"))
                                      : landmark_embedding_cache_path(rig, *plugin, detector.model_id());
  write_landmark_embedding(out, embedding);
  int contours = 0;
  for (const EmbeddedPoint& point : embedding.points) contours += point.kind == EmbeddedPoint::Kind::kContour;
  std::cout << "wrote " << out.string() << ": " << embedding.points.size() << " " << embedding.layout
            << " points (" << contours << " on the jaw contour) from " << embedding.renders << " of "
            << calibration.views.count << " renders with a face\n";

  CalibrationViews held_out = calibration.views;
  held_out.count = std::max(1, calibration.views.count / 4);
  held_out.seed = calibration.views.seed + 1;
  const EmbeddingAccuracy accuracy = measure_embedding(context, rig, detector, embedding, held_out);
  std::cout << "held out: " << accuracy.renders << " of " << held_out.count
            << " renders with a face; detection-to-embedding distance at " << held_out.width << "x"
            << held_out.height << ", mean (median):\n" << std::fixed << std::setprecision(2);
  for (const auto& [group, px] : accuracy.group_mean_px)
    std::cout << "  " << std::setw(6) << group << "  " << px << " px (" << accuracy.group_median_px.at(group)
              << ")\n";
  return kExitOk;
}

}  // namespace

int run_rig(const std::vector<std::string>& args, const GlobalOptions& global) {
  if (args.empty() || args[0] == "--help" || args[0] == "help") {
    std::cout << kHelp;
    return args.empty() ? kExitUsage : kExitOk;
  }
  const std::string action = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (action == "info") {
    const Arguments a(rest, {"identity-modes"}, {"json", "help"});
    if (a.flag("help")) return std::cout << kHelp, kExitOk;
    const RigLoadOptions options = load_options(a);
    const Rig rig = load_rig(a.one_positional("RIG"), options);
    if (a.flag("json"))
      std::cout << json::dump(rig_json(rig, options));
    else
      print_rig(rig, options);
    return kExitOk;
  }
  if (action == "compile") {
    const Arguments a(rest, {"identity-modes"}, {"help"});
    if (a.flag("help")) return std::cout << kHelp, kExitOk;
    const auto start = std::chrono::steady_clock::now();
    const fs::path cache = compile_rig(a.one_positional("RIG"), load_options(a));
    std::cout << "compiled " << a.one_positional("RIG") << " -> " << cache.string() << " in "
              << std::setprecision(3)
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s\n";
    return kExitOk;
  }
  if (action == "eval") {
    const Arguments a(rest, {"shot", "out", "random", "identity-modes", "runs"}, {"help"});
    if (a.flag("help")) return std::cout << kHelp, kExitOk;
    return run_eval(a, global);
  }
  if (action == "calibrate-landmarks") {
    const Arguments a(rest, {"plugin", "renders", "yaw-range", "seed", "out"}, {"help"});
    if (a.flag("help")) return std::cout << kHelp, kExitOk;
    return run_calibrate_landmarks(a, global);
  }
  throw Error(ErrorKind::kUsage, "unknown rig action '" + action + "' (info, compile, eval, calibrate-landmarks)");
}

}  // namespace facelab::cli
