// bench_solve: the photometric solve (ActorSolver, default policy) on synthetic ICT frames made here by FaceLab's
// own image model (RigRenderer over the synthetic background, sensor noise), at 640×480 and 1920×1080: per
// tracked frame (ActorSolver::track from a perturbed state: about 1.4°, 6 mm and 0.05 in every weight) the
// linearisation split into render / normal derivatives / kernel / host, the LM steps, the cost evaluations, iterations and s/frame;
// the keyframe stages (ActorSolver::solve_keyframes, 4 frames, an unknown actor); and the linearisation kernel
// alone (DeviceTermKernel::linearize on fixed samples, 86 and 136 columns) against its twin and as a fraction of
// the FMA peak measured in the same run (bench/peak).
//   bench_solve [--rig rig.json] [--plugins DIR] [--out DIR] [--device SPEC] [--tracked N] [--kernel-alone]
//               [--tile RxW] [--runs N]
// --kernel-alone skips the tracking and keyframe rows (a kernel's figures in a minute); --tile adds a tile shape of
// the reduction (ReductionTile) to the kernel-alone comparison; --runs sets its runs per shape (15).
// Targets: 1080p tracking <= 0.5 s/frame on 2 cores; the reduction >= 30% of the measured FMA peak.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "facelab/compute.h"
#include "facelab/device_rig.h"
#include "facelab/linearize.h"
#include "facelab/loss_term.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/solve.h"
#include "facelab/synth.h"
#include "peak.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr double kTrackingTargetS = 0.5;
constexpr double kReductionTargetFraction = 0.3;
constexpr int kIdentityModes = 50;
constexpr int kKeyframes = 4;

// The truth of frame i: a slow head turn and nod with a few expressions opening and closing.
struct FrameTruth {
  Pose pose;
  std::vector<double> weights;  // expression weights
};

FrameTruth truth_of(const Rig& rig, const Intrinsics& camera, int i) {
  FrameTruth t;
  const double phase = 0.6 * i;
  t.pose.translation = framing_translation(rig, camera, 0.4);
  t.pose.rotation = yaw_pitch_roll(10 * std::sin(phase), -4 + 3 * std::cos(phase), 2);
  t.weights.assign(rig.expression_count(), 0.0);
  const auto set = [&](const char* name, double value) { t.weights[rig.expression_index(name)] = value; };
  set("jawOpen", 0.3 + 0.15 * std::sin(phase));
  set("mouthClose", 0.1);
  set("browInnerUp_L", 0.4 + 0.2 * std::cos(phase));
  set("eyeBlink_R", 0.2 + 0.1 * std::sin(2 * phase));
  set("mouthSmile_L", 0.3 + 0.2 * std::sin(phase + 1));
  return t;
}

// The start of a tracked frame: the truth moved as tests/solve/frame_fixture.h's perturbed(1).
ActorFrame perturbed(const FrameTruth& t, const ShLight& light, int frame) {
  ActorFrame f;
  f.frame = frame;
  f.status = FrameStatus::kOk;
  f.pose = t.pose;
  f.pose.rotation[0] += 0.015;
  f.pose.rotation[1] -= 0.02;
  f.pose.translation[0] += 0.3;
  f.pose.translation[2] -= 0.5;
  f.weights = t.weights;
  for (std::size_t j = 0; j < f.weights.size(); ++j)
    f.weights[j] = std::clamp(f.weights[j] + 0.05 * std::sin(3.1 * j + 1.0), 0.0, 1.0);
  f.light = light;
  for (auto& row : f.light)
    for (float& v : row) v *= 1.1f;
  return f;
}

struct Scene {
  Intrinsics camera;
  std::vector<FrameTruth> truth;
  std::vector<Image> plates;
};

Scene render_scene(compute::Context& context, const Rig& rig, const std::vector<float>& albedo,
                   const std::vector<double>& identity, const ShLight& light, int width, int height, int frames) {
  Scene scene;
  scene.camera = Intrinsics::from_fov_y(30, width, height);
  RigRenderer renderer(context, rig, kIdentityModes, albedo);
  for (int i = 0; i < frames; ++i) {
    scene.truth.push_back(truth_of(rig, scene.camera, i));
    RigCoefficients c;
    c.expressions.assign(scene.truth.back().weights.begin(), scene.truth.back().weights.end());
    c.identity.assign(identity.begin(), identity.end());
    renderer.render(c, scene.truth.back().pose, scene.camera, light, 1.0f);  // the solve's default skin
    Image plate = synthetic_background(width, height);
    composite(renderer.shaded(), plate);
    add_sensor_noise(plate, 0.005, 11, i + 1);
    scene.plates.push_back(std::move(plate));
  }
  return scene;
}

ActorInputs inputs_of(const Rig& rig, const Scene& scene, bool unknown_actor) {
  ActorInputs in;
  in.rig = &rig;
  in.camera = scene.camera;
  in.plate = [&scene](int frame) -> const Image& { return scene.plates.at(frame - 1); };
  in.solve_identity = unknown_actor;
  in.solve_albedo = unknown_actor;
  return in;
}

ActorSolver::Timings minus(const ActorSolver::Timings& a, const ActorSolver::Timings& b) {
  ActorSolver::Timings d;
  d.render_ms = a.render_ms - b.render_ms;
  d.normal_derivatives_ms = a.normal_derivatives_ms - b.normal_derivatives_ms;
  d.linearize_ms = a.linearize_ms - b.linearize_ms;
  d.reduction_ms = a.reduction_ms - b.reduction_ms;
  d.combine_ms = a.combine_ms - b.combine_ms;
  d.step_ms = a.step_ms - b.step_ms;
  d.cost_ms = a.cost_ms - b.cost_ms;
  d.linearizations = a.linearizations - b.linearizations;
  d.cost_evaluations = a.cost_evaluations - b.cost_evaluations;
  return d;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Tracking: each frame from its perturbed start, the per-frame split from the solver's Timings.
json::Value bench_tracking(compute::Context& context, const PluginHost& host, const Rig& rig, const Scene& scene,
                           const std::vector<float>& albedo, const std::vector<double>& identity,
                           const ShLight& light, int tracked) {
  const SolvePolicy policy = SolvePolicy::defaults();
  ActorSolver solver(context, host, policy, inputs_of(rig, scene, false));
  ActorState state;
  for (int i = 0; i < static_cast<int>(scene.truth.size()); ++i)
    state.frames.push_back(perturbed(scene.truth[i], light, i + 1));
  state.identity = identity;
  state.albedo = albedo;
  state.light = light;
  // A first frame outside the timing: it builds the kernels for this column count.
  solver.track(state, 0);
  std::vector<double> total, render, normal_derivatives, kernel, reduction, combine, step, cost, other, iterations,
      linearizations, costs, rotation_after;
  for (int i = 1; i <= tracked && i < static_cast<int>(scene.truth.size()); ++i) {
    const ActorSolver::Timings before = solver.timings();
    const StageReport r = solver.track(state, i);
    const ActorSolver::Timings d = minus(solver.timings(), before);
    total.push_back(r.seconds);
    render.push_back(d.render_ms);
    normal_derivatives.push_back(d.normal_derivatives_ms);
    kernel.push_back(d.linearize_ms);
    reduction.push_back(d.reduction_ms);
    combine.push_back(d.combine_ms);
    step.push_back(d.step_ms);
    cost.push_back(d.cost_ms);
    iterations.push_back(r.iterations);
    linearizations.push_back(d.linearizations);
    costs.push_back(d.cost_evaluations);
    other.push_back(1000 * r.seconds - (d.render_ms + d.normal_derivatives_ms + d.linearize_ms + d.reduction_ms +
                                        d.combine_ms + d.step_ms + d.cost_ms));
    rotation_after.push_back(rotation_difference_deg(state.frames[i].pose, scene.truth[i].pose));
  }
  const double s = median(total);
  return {{"frames_timed", static_cast<int>(total.size())},
          {"seconds_per_frame", s},
          {"seconds_per_frame_min", *std::min_element(total.begin(), total.end())},
          {"render_ms", median(render)},
          {"normal_derivatives_ms", median(normal_derivatives)},
          {"kernel_ms", median(kernel)},
          {"host_reduction_ms", median(reduction)},
          {"combine_ms", median(combine)},
          {"step_ms", median(step)},
          {"cost_ms", median(cost)},
          {"other_ms", median(other)},
          {"iterations", median(iterations)},
          {"linearizations", median(linearizations)},
          {"cost_evaluations", median(costs)},
          {"rotation_error_after_deg", median(rotation_after)}};
}

// The keyframe stages of the default policy on the first kKeyframes frames of an unknown actor (identity 0, a
// mean albedo): seconds per stage and in all.
json::Value bench_keyframes(compute::Context& context, const PluginHost& host, const Rig& rig, const Scene& scene,
                            const ShLight& light) {
  const SolvePolicy policy = SolvePolicy::defaults();
  ActorSolver solver(context, host, policy, inputs_of(rig, scene, true));
  ActorState state;
  for (int i = 0; i < kKeyframes; ++i) {
    state.frames.push_back(perturbed(scene.truth[i], light, i + 1));
    state.keyframes.push_back(i);
  }
  state.identity.assign(kIdentityModes, 0.0);
  state.albedo = skin_albedo(rig, 99);
  state.light = light;
  json::Value stages = json::Value::array();
  double total = 0;
  for (const SolveStage& stage : policy.stages) {
    const StageReport r = solver.solve_keyframes(state, stage);
    total += r.seconds;
    json::Value levels = json::Value::array();
    for (const LevelCost& l : r.levels)
      levels.push_back({{"level", l.level}, {"cost_before", l.before}, {"cost_after", l.after}, {"iterations", l.iterations}});
    stages.push_back({{"stage", r.name}, {"seconds", r.seconds}, {"iterations", r.iterations}, {"levels", levels}});
  }
  return {{"frames", kKeyframes}, {"seconds", total}, {"stages", stages}};
}

// The linearisation kernel alone on fixed samples (up to 6000) of the first frame, against its twin; flops counted as
// 2 per multiply-add of the JᵀWJ upper triangle and JᵀWr over every row of every chunk, plus the row fill
// (per weights/identity column and sample: 9 multiply-adds per rig shape, 9 for the barycentric sum, 9 for the
// rotation, then 3 per row).
json::Value bench_kernel(compute::Context& context, const PluginHost& host, const Rig& rig, const Scene& scene,
                         const std::vector<float>& albedo, const std::vector<double>& identity, const ShLight& light,
                         bool with_identity, ReductionTile tile, int runs, NormalEquations& result) {
  const LossTerm term(host, "photometric", json::Value::parse(R"({"robust": {"kind": "huber", "scale": 0.05}})"));
  DeviceRig device(context, rig, kIdentityModes);
  device.set_albedo(albedo);
  const WeightCoupling coupling = WeightCoupling::of(rig.expression_names);
  const ActorFrame start = perturbed(scene.truth[0], light, 1);
  RigCoefficients c;
  c.expressions.assign(start.weights.begin(), start.weights.end());
  c.identity.assign(identity.begin(), identity.end());
  device.evaluate(c, start.pose, scene.camera);
  const SurfaceSamples samples = device.draw_samples(scene.camera, 6000);
  const PlateWindow window = make_plate_window(scene.plates[0], device.sample_window(scene.camera, 8));
  FrameColumns layout;
  layout.pose = layout.weights = layout.light = true;
  layout.identity = with_identity;
  layout.expression_count = rig.expression_count();
  layout.identity_modes = kIdentityModes;
  const ColumnTable table = ColumnTable::build(layout, coupling, coupling.parameters(start.weights));
  DeviceTermKernel kernel(context, term, tile);
  kernel.set_samples(samples, rig.triangles, rig.vertex_count);
  kernel.set_plate(window);
  const DeviceFrameInputs in = device.linearization_inputs(start.pose, scene.camera, start.light, table);

  // The kernel's two parts alone (KernelParts), the issue's "residual + Jacobian" and "reduction", for the default
  // tile: each built on its own and timed in the same runs as the whole, so that a neighbour's load on this shared
  // machine falls on all three alike.
  std::vector<std::unique_ptr<DeviceTermKernel>> part_kernels;
  if (tile.rows == 0)
    for (const KernelParts p : {KernelParts::kSamplesAndRows, KernelParts::kReduction}) {
      part_kernels.push_back(std::make_unique<DeviceTermKernel>(context, term, tile, p));
      part_kernels.back()->set_samples(samples, rig.triangles, rig.vertex_count);
      part_kernels.back()->set_plate(window);
      part_kernels.back()->linearize(in, table);
    }
  const NormalEquations first = kernel.linearize(in, table);
  std::vector<double> kernel_ms, wall_ms, cost_ms;
  std::vector<std::vector<double>> part_ms(part_kernels.size());
  bool identical = true;
  for (int run = 0; run < runs; ++run) {
    const Stopwatch watch;
    const NormalEquations again = kernel.linearize(in, table);
    wall_ms.push_back(watch.elapsed_ms());
    kernel_ms.push_back(kernel.last_kernel_ms());
    identical = identical && again.hessian == first.hessian && again.gradient == first.gradient &&
                again.cost == first.cost;
    kernel.cost(in);
    cost_ms.push_back(kernel.last_kernel_ms());
    for (std::size_t k = 0; k < part_kernels.size(); ++k) {
      part_kernels[k]->linearize(in, table);
      part_ms[k].push_back(part_kernels[k]->last_kernel_ms());
    }
  }
  const double rows_ms = part_kernels.empty() ? std::nan("") : median(part_ms[0]);
  const double sums_ms = part_kernels.empty() ? std::nan("") : median(part_ms[1]);
  const double sums_min_ms =
      part_kernels.empty() ? std::nan("") : *std::min_element(part_ms[1].begin(), part_ms[1].end());

  const DeviceRig::HostCopies copies = device.read();
  TwinFrameInputs twin_in;
  twin_in.camera_positions = &copies.camera_positions;
  twin_in.normals = &copies.normals;
  twin_in.albedo = &albedo;
  twin_in.triangles = &rig.triangles;
  const std::vector<float> normal_derivatives = device.host_normal_derivatives(copies, table, start.pose);
  twin_in.normal_derivatives = &normal_derivatives;
  twin_in.vertex_count = rig.vertex_count;
  twin_in.pose = start.pose;
  twin_in.camera = scene.camera;
  twin_in.light = start.light;
  std::vector<double> twin_ms;
  NormalEquations twin;
  for (int run = 0; run < std::max(2, runs / 4); ++run) {
    const Stopwatch watch;
    twin = linearize_twin(term, samples, window, twin_in, table);
    twin_ms.push_back(watch.elapsed_ms());
  }
  double worst = 0;
  const int n = first.columns;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double scale = std::sqrt(twin.hessian[i * n + i] * twin.hessian[j * n + j]);
      if (scale > 0) worst = std::max(worst, std::fabs(first.hessian[i * n + j] - twin.hessian[i * n + j]) / scale);
    }

  // The work the kernel does: every chunk of every work-group runs all its rows, padded samples included.
  const int chunk = kernel.samples_per_chunk(), rows_per_sample = 3;
  const int groups = (samples.count() + kernel.samples_per_group() - 1) / kernel.samples_per_group();
  long chunks = 0;
  for (int g = 0; g < groups; ++g) {
    const int in_group = std::min(kernel.samples_per_group(), samples.count() - g * kernel.samples_per_group());
    chunks += (in_group + chunk - 1) / chunk;
  }
  const double rows = double(chunks) * chunk * rows_per_sample;
  const double entries = n * (n + 1) / 2.0;
  double fill_per_sample = 0;
  for (int col = 0; col < table.count(); ++col) {
    const int shapes = (table.columns[4 * col + 2] >= 0) + (table.columns[4 * col + 3] >= 0);
    if (shapes > 0) fill_per_sample += 2.0 * (9 * shapes + 18) + 2.0 * 3 * rows_per_sample;
  }
  const double reduction_flops = 2.0 * rows * (entries + n);
  const double flops = reduction_flops + fill_per_sample * double(chunks) * chunk;
  result = first;
  const double ms = median(kernel_ms);
  const double gflops = flops / (ms * 1e6);
  json::Value parts = json::Value::object();
  if (std::isfinite(sums_ms)) {
    parts["samples_and_rows_ms"] = rows_ms;
    parts["reduction_ms"] = sums_ms;
    parts["reduction_gflops"] = reduction_flops / (sums_ms * 1e6);
    parts["reduction_min_ms"] = sums_min_ms;
    parts["reduction_gflops_at_min"] = reduction_flops / (sums_min_ms * 1e6);
    parts["parts_over_whole"] = (rows_ms + sums_ms) / ms;
  }
  return {{"columns", n},
          {"samples", samples.count()},
          {"residuals", first.residuals},
          {"work_groups", groups},
          {"group_size", kernel.group_size()},
          {"tile", std::to_string(kernel.tile().rows) + "x" + std::to_string(kernel.tile().width)},
          {"samples_per_group", kernel.samples_per_group()},
          {"kernel_ms", ms},
          {"kernel_min_ms", *std::min_element(kernel_ms.begin(), kernel_ms.end())},
          {"linearize_wall_ms", median(wall_ms)},
          {"cost_kernel_ms", median(cost_ms)},
          {"twin_ms", median(twin_ms)},
          {"twin_over_device", median(twin_ms) / ms},
          {"gflop_per_run", flops * 1e-9},
          {"reduction_share_of_flops", reduction_flops / flops},
          {"gflops", gflops},
          // The cost kernel evaluates the same samples without rows or sums: what is left of the linearisation
          // kernel after it is about the row fill and the reduction alone.
          {"gflops_without_sample_evaluation", flops / (std::max(ms - median(cost_ms), 1e-6) * 1e6)},
          {"parts", parts},
          {"bit_identical_across_runs", identical},
          {"hessian_vs_twin_relative", worst}};
}

int run(int argc, char** argv) {
  compute::Context context(argument(argc, argv, "--device", ""));
  const PluginHost host({argument(argc, argv, "--plugins", FACELAB_BENCH_PLUGIN_DIR)});
  const int tracked = std::stoi(argument(argc, argv, "--tracked", "3"));
  RigLoadOptions load;
  load.identity_modes = kIdentityModes;
  const Rig rig = load_rig(argument(argc, argv, "--rig", "assets/ict-facekit/rig.json"), load);
  const double load_before = load_average();

  // The actor: a fixed identity and albedo, the synth's key/fill light.
  std::vector<double> identity(kIdentityModes);
  for (int k = 0; k < kIdentityModes; ++k) identity[k] = 0.6 * std::sin(1.7 * k + 0.3);
  const std::vector<float> albedo = skin_albedo(rig, 7);
  const ShLight light = key_fill_light(3);

  const bool kernel_alone = std::find(argv + 1, argv + argc, std::string("--kernel-alone")) != argv + argc;
  Report report(kernel_alone ? "solve_kernel" : "solve");
  report.set("device", context.device().platform + " / " + context.device().name);
  const PeakFigures peak_before = measure_peak(context, 5);
  std::cout << "FMA peak " << peak_before.fma_gflops << " GFLOP/s (" << peak_before.fma_variant << "), read "
            << peak_before.read_gbps << " GB/s\n";

  json::Value kernels = json::Value::array();
  PeakFigures peak_kernel_before, peak_kernel_after;
  json::Value hd_tracking, hd_kernel;  // the 1080p row; the 136-column kernel
  const int frames = std::max(kKeyframes, tracked + 1);
  struct Size {
    int width, height;
  };
  std::vector<Size> sizes = {Size{640, 480}, Size{1920, 1080}};
  if (kernel_alone) sizes.erase(sizes.begin());
  for (const Size size : sizes) {
    const std::string name = std::to_string(size.width) + "x" + std::to_string(size.height);
    const Scene scene = render_scene(context, rig, albedo, identity, light, size.width, size.height, frames);
    if (!kernel_alone) {
      std::cout << name << ": tracking " << tracked << " frames\n" << std::flush;
      json::Value row = bench_tracking(context, host, rig, scene, albedo, identity, light, tracked);
      std::cout << name << ": keyframes\n" << std::flush;
      const json::Value keyframes = bench_keyframes(context, host, rig, scene, light);
      row["size"] = name;
      row["keyframe_stages_s"] = keyframes["seconds"];
      row["keyframes"] = keyframes;
      if (size.width == 1920) hd_tracking = row;
      report.add_row(row);
    }
    if (size.width == 1920) {  // the larger face: the sample grid reaches its 6000
      // Tile 1x1 (one entry of JᵀWJ per work-item), the GPU's 4x1 and any --tile against the device's default, in
      // the same run: the sums must be bit-identical. The peak is measured right before and after, since the
      // load of this shared machine moves within a run.
      peak_kernel_before = measure_peak(context, 5);
      const int runs = std::stoi(argument(argc, argv, "--runs", "15"));
      std::vector<ReductionTile> tiles = {{1, 1}, {4, 1}};
      if (const std::string t = argument(argc, argv, "--tile", ""); !t.empty())
        tiles.push_back({std::stoi(t.substr(0, t.find('x'))), std::stoi(t.substr(t.find('x') + 1))});
      tiles.push_back({});
      for (bool with_identity : {false, true}) {
        NormalEquations one, other;
        json::Value k1;
        for (const ReductionTile tile : tiles) {
          json::Value k = bench_kernel(context, host, rig, scene, albedo, identity, light, with_identity, tile, runs,
                                       k1.is_null() ? one : other);
          k["size"] = name;
          k["default_tile"] = tile.rows == 0;
          if (k1.is_null()) {
            k1 = k;
          } else {
            k["speedup_over_tile_1x1"] = k1["kernel_ms"].get<double>() / k["kernel_ms"].get<double>();
            k["bit_identical_to_tile_1x1"] =
                one.hessian == other.hessian && one.gradient == other.gradient && one.cost == other.cost;
          }
          kernels.push_back(k);
          std::cout << "kernel alone, " << k["columns"] << " columns, tile " << k["tile"].get<std::string>() << ": "
                    << k["kernel_ms"] << " ms\n" << std::flush;
        }
      }
      peak_kernel_after = measure_peak(context, 5);
    }
  }
  const double fma = 0.5 * (peak_kernel_before.fma_gflops + peak_kernel_after.fma_gflops);
  for (json::Value& k : kernels) {
    k["fraction_of_fma_peak"] = k["gflops"].get<double>() / fma;
    k["fraction_of_fma_peak_without_sample_evaluation"] = k["gflops_without_sample_evaluation"].get<double>() / fma;
    if (k["parts"].contains("reduction_gflops")) {
      k["parts"]["reduction_fraction_of_fma_peak"] = k["parts"]["reduction_gflops"].get<double>() / fma;
      k["parts"]["reduction_fraction_of_fma_peak_at_min"] = k["parts"]["reduction_gflops_at_min"].get<double>() / fma;
    }
  }
  hd_kernel = kernels.back();  // the default tile with 136 columns

  report.set("kernel_alone", kernels);
  report.set("peak", {{"fma_gflops_at_start", peak_before.fma_gflops},
                      {"fma_gflops_before_kernel_alone", peak_kernel_before.fma_gflops},
                      {"fma_gflops_after_kernel_alone", peak_kernel_after.fma_gflops},
                      {"fma_gflops", fma}, {"fma_variant", peak_kernel_before.fma_variant},
                      {"read_gbps", peak_before.read_gbps}, {"copy_gbps", peak_before.copy_gbps},
                      {"host_fma_gflops", peak_before.host_fma_gflops}});
  report.set("method",
             "default SolvePolicy (tracking: light+pose+weights, 6 LM iterations at levels 1 and 0, 6000 samples; "
             "keyframes: its four stages); frames rendered here by RigRenderer over synthetic_background with "
             "0.005 sensor noise, ICT with 50 identity modes, face 40% of the frame height; tracking from the "
             "truth perturbed by ~1.4 deg, 6 mm, 0.05 per weight and +10% light, one untimed frame first (kernel "
             "builds), then medians over the timed frames of ActorSolver::Timings differences: render (rig eval "
             "+ normals + raster + sample draw + plate window of each linearisation), kernel (linearisation "
             "kernel, profiling events), host_reduction (sample uploads, read back, combine in double), combine "
             "(into the problem, albedo gather, host terms), step (damped solves), cost (cost evaluations, "
             "their rig evaluations included), other (the rest of the wall clock). kernel_alone: 15 runs (--runs) after "
             "one warm-up on the 1920x1080 frame's samples for each tile shape of the reduction (1x1, 4x1, any "
             "--tile, the device's default, which the targets take), twin single-threaded wall clock; for the default tile "
             "also its two parts alone (KernelParts: the samples and their rows, and the reduction over rows of "
             "constants), timed in the same runs as the whole, the reduction target taken on the latter's median "
             "(its fastest run beside it); flops: 2 per "
             "multiply-add of the JᵀWJ upper triangle and JᵀWr over every row of every chunk plus the row "
             "fill; the sample evaluation itself is not counted; fractions of the FMA peak against the mean of "
             "bench/peak's measure_peak() right before and right after the kernel_alone runs");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  const double hd_s = kernel_alone ? std::nan("") : hd_tracking["seconds_per_frame"].get<double>();
  // The issue splits the linearisation into render / residual + Jacobian / reduction and sets the target on the
  // reduction: the kernel's reduction part alone. The whole kernel's fraction stands beside it.
  const double fraction = hd_kernel["parts"]["reduction_fraction_of_fma_peak"].get<double>();
  const double whole = hd_kernel["fraction_of_fma_peak"].get<double>();
  json::Value targets = {{"tracking_1920x1080_s_per_frame_at_most", kTrackingTargetS},
                         {"reduction_fraction_of_fma_peak_at_least", kReductionTargetFraction},
                         {"reduction_fraction_of_fma_peak", fraction},
                         {"whole_kernel_fraction_of_fma_peak", whole},
                         {"reduction_met", fraction >= kReductionTargetFraction}};
  if (!kernel_alone) targets["tracking_met"] = hd_s <= kTrackingTargetS;
  report.set("targets", targets);
  report.print_table({"size", "seconds_per_frame", "render_ms", "normal_derivatives_ms", "kernel_ms", "host_reduction_ms", "combine_ms",
                      "step_ms", "cost_ms", "other_ms", "iterations", "linearizations", "cost_evaluations",
                      "keyframe_stages_s"});
  for (const json::Value& k : kernels)
    std::cout << "kernel alone, " << k["columns"] << " columns, tile " << k["tile"].get<std::string>() << ", " << k["samples"]
              << " samples: " << k["kernel_ms"]
              << " ms (cost kernel " << k["cost_kernel_ms"] << " ms), twin " << k["twin_ms"] << " ms (x"
              << k["twin_over_device"] << "), " << k["gflops"] << " GFLOP/s = " << k["fraction_of_fma_peak"]
              << " of the FMA peak (" << k["fraction_of_fma_peak_without_sample_evaluation"]
              << " without the sample evaluation), bit-identical " << k["bit_identical_across_runs"] << ", vs twin "
              << k["hessian_vs_twin_relative"] << "\n";
  for (const json::Value& k : kernels)
    if (k["parts"].contains("reduction_ms"))
      std::cout << "kernel parts alone, " << k["columns"] << " columns, tile " << k["tile"].get<std::string>()
                << ": samples and rows " << k["parts"]["samples_and_rows_ms"] << " ms, reduction "
                << k["parts"]["reduction_ms"] << " ms = " << k["parts"]["reduction_fraction_of_fma_peak"]
                << " of the FMA peak (fastest run " << k["parts"]["reduction_fraction_of_fma_peak_at_min"]
                << "); the parts sum to " << k["parts"]["parts_over_whole"] << " of the whole\n";
  const std::string tracking_text =
      kernel_alone ? "not measured (--kernel-alone)"
                   : std::to_string(hd_s) + " s/frame (<= 0.5: " + (hd_s <= kTrackingTargetS ? "met" : "not met") + ")";
  std::cout << "targets: 1080p tracking " << tracking_text << ", reduction " << fraction << " of the FMA peak " << fma
            << " GFLOP/s (>= 0.3: " << (fraction >= kReductionTargetFraction ? "met" : "not met")
            << "; the whole kernel " << whole << "); load average " << load_before << " -> " << load_average() << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) { return facelab::bench::run_main("bench_solve", facelab::bench::run, argc, argv); }
