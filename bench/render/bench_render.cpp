// bench_render: one frame of the solver's render on the ICT head (no identity modes): rig evaluation,
// normals, the face region (≈ 18.5k triangles) rasterised over its bounding box with the face 40% of the
// frame height, SH shading of that region, and the Embree refit + 68 landmark visibility queries, at
// 640×480, 1280×720, 1920×1080 and 3840×2160. The rasteriser's depth tests (tile binning, atom_min, CAS
// loop) are compared in the same rounds, with the single-core twin as baseline.
//   bench_render [--rig rig.json] [--out DIR] [--device SPEC]
// Targets at 1920×1080: raster <= 15 ms, whole render (rig eval + normals + raster + shade) <= 30 ms.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "facelab/compute.h"
#include "facelab/normals.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/shading.h"
#include "facelab/vertex_visibility.h"
#include "facelab/visibility_buffer.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kWarmup = 3;
constexpr int kRuns = 25;
constexpr double kRasterTargetMs = 15.0;
constexpr double kWholeTargetMs = 30.0;

// The machine's CPU time so far from /proc/stat: (all, steal). Steal is time the hypervisor gave to other
// guests; with the load average it says how much of the machine this run had.
std::pair<double, double> cpu_ticks() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  double value = 0, all = 0, steal = 0;
  in >> cpu;
  for (int field = 0; field < 8 && in >> value; ++field) {
    all += value;
    if (field == 7) steal = value;
  }
  return {all, steal};
}

template <typename T>
cl::Buffer device_copy(compute::Context& context, const std::vector<T>& values) {
  cl_int status = CL_SUCCESS;
  std::vector<T> copy = values;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, copy.size() * sizeof(T),
                    copy.data(), &status);
  compute::check(status, "uploading a benchmark buffer");
  return buffer;
}

// Named samples of one measurement, taken in rounds (each round runs every case once) so that load from
// other processes on this shared machine hits all cases alike.
class Samples {
 public:
  void add(const std::string& name, double ms) {
    if (recording_) samples_[name].push_back(ms);
  }
  void record(bool on) { recording_ = on; }
  double median(const std::string& name) const { return summarise(samples_.at(name)).median_ms; }
  double min(const std::string& name) const { return summarise(samples_.at(name)).min_ms; }

 private:
  bool recording_ = false;
  std::map<std::string, std::vector<double>> samples_;
};

struct Size {
  int width, height;
  std::string name() const { return std::to_string(width) + "x" + std::to_string(height); }
};

int run(int argc, char** argv) {
  const double load_before = load_average();
  const std::pair<double, double> ticks_before = cpu_ticks();
  RigLoadOptions options;
  options.identity_modes = 0;
  const Rig rig = load_rig(argument(argc, argv, "--rig", "assets/ict-facekit/rig.json"), options);
  compute::Context context(argument(argc, argv, "--device", ""));

  const RigRegion& face = rig.region("face");
  std::vector<std::int32_t> face_triangles;
  for (int t = rig.first_triangle[face.first_face]; t < rig.first_triangle[face.last_face + 1]; ++t)
    face_triangles.push_back(t);
  std::vector<int> face_vertices;
  for (int v = face.first_vertex; v <= face.last_vertex; ++v) face_vertices.push_back(v);
  const std::vector<int>& landmarks = rig.landmarks.at("ibug68");

  // Face 40% of the frame height: with fy = (H/2)/tan(fov/2) the distance does not depend on the size.
  float low = INFINITY, high = -INFINITY;
  for (int v : face_vertices) {
    low = std::min(low, rig.neutral[3 * v + 1]);
    high = std::max(high, rig.neutral[3 * v + 1]);
  }
  const double fov_y_deg = 30.0;
  Pose pose;
  pose.rotation = {0.05, -0.25, 0.02};
  pose.translation = {0.0, 0.0, (high - low) / (0.8 * std::tan(fov_y_deg * M_PI / 360.0))};
  RigCoefficients coefficients;
  coefficients.expressions.assign(rig.expression_count(), 0.0f);
  coefficients.expressions[rig.expression_index("jawOpen")] = 0.3f;
  coefficients.expressions[rig.expression_index("mouthSmile_L")] = 0.6f;

  RigEvaluator evaluator(context, rig, 0);
  const VertexTriangles adjacency = build_vertex_triangles(rig.triangles, rig.vertex_count, face_triangles);
  NormalsKernel normals(context, rig.triangles, rig.vertex_count, adjacency);
  const cl::Buffer triangles = device_copy(context, rig.triangles);
  const cl::Buffer ids = device_copy(context, face_triangles);
  const int id_count = static_cast<int>(face_triangles.size());
  std::vector<float> skin(3 * static_cast<std::size_t>(rig.vertex_count));
  for (std::size_t v = 0; v < skin.size() / 3; ++v) {
    skin[3 * v + 0] = 0.72f;
    skin[3 * v + 1] = 0.52f;
    skin[3 * v + 2] = 0.42f;
  }
  const cl::Buffer albedo = device_copy(context, skin);
  ShLight light = constant_light(0.8f, 0.8f, 0.8f);
  light[2] = {0.3f, 0.3f, 0.3f};  // a band-1 term, so the colour depends on the normal
  Shader shader(context);
  VertexVisibility visibility(rig.triangles, rig.vertex_count, opaque_triangles(rig));
  std::vector<float> host_positions(3 * static_cast<std::size_t>(rig.vertex_count));

  const Size sizes[] = {{640, 480}, {1280, 720}, {1920, 1080}, {3840, 2160}};
  const DepthTest depth_tests[] = {DepthTest::kTileBinning, DepthTest::kAtomicMin, DepthTest::kCompareExchange};
  const char* depth_test_names[] = {"binning", "atomic_min", "cas"};
  struct Frame {
    Size size;
    Intrinsics camera;
    PixelRegion region;
    std::unique_ptr<Rasteriser> rasterisers[3];
  };
  std::vector<Frame> frames;
  for (const Size& s : sizes) {
    const Intrinsics camera = Intrinsics::from_fov_y(fov_y_deg, s.width, s.height);
    evaluator.evaluate(coefficients, pose, camera);
    Frame f{s, camera, bounding_region(evaluator.read().pixels, face_vertices, s.width, s.height), {}};
    for (int m = 0; m < 3; ++m) f.rasterisers[m] = std::make_unique<Rasteriser>(context, depth_tests[m]);
    frames.push_back(std::move(f));
  }
  Frame& hd = frames[2];

  // One whole frame: every stage's device time (host time for the Embree stage, which includes reading the
  // camera positions back) and the wall clock around all of it.
  Samples samples;
  auto render_frame = [&](Frame& f) {
    const std::string size = f.size.name();
    Stopwatch wall;
    evaluator.evaluate(coefficients, pose, f.camera);
    samples.add("rig_eval_" + size, evaluator.last_kernel_ms());
    normals.compute(evaluator.camera_positions());
    samples.add("normals_" + size, normals.last_kernel_ms());
    Rasteriser& raster = *f.rasterisers[0];
    raster.rasterise(evaluator.camera_positions(), triangles, ids, id_count, f.camera, f.region);
    const RasterTimes& t = raster.last_times();
    samples.add("raster_" + size, t.total_ms());
    samples.add("raster_project_" + size, t.project_ms);
    samples.add("raster_bin_" + size, t.bin_ms);
    samples.add("raster_tile_" + size, t.cover_ms);
    shader.shade(f.region, raster.triangle_buffer(), raster.barycentric_buffer(), triangles,
                 evaluator.camera_positions(), normals.normals(), albedo, light, KeyLight{}, nullptr, 1.0f);
    samples.add("shade_" + size, shader.last_kernel_ms());
    const double render_wall = wall.elapsed_ms();
    Stopwatch host;
    compute::check(context.queue().enqueueReadBuffer(evaluator.camera_positions(), CL_TRUE, 0,
                                                     host_positions.size() * sizeof(float), host_positions.data()),
                   "reading the camera positions");
    visibility.update(host_positions);
    const std::vector<std::uint8_t> seen = visibility.visible(landmarks);
    samples.add("visibility_" + size, host.elapsed_ms());
    samples.add("render_wall_" + size, render_wall);
    samples.add("frame_wall_" + size, wall.elapsed_ms());
    return std::count(seen.begin(), seen.end(), 1);
  };

  evaluator.evaluate(coefficients, pose, hd.camera);
  const RigEvaluation hd_evaluation = evaluator.read();
  long visible_landmarks = 0;
  for (int round = 0; round < kWarmup + kRuns; ++round) {
    samples.record(round >= kWarmup);
    for (Frame& f : frames) {
      visible_landmarks = render_frame(f);
      for (int m = 1; m < 3; ++m) {
        f.rasterisers[m]->rasterise(evaluator.camera_positions(), triangles, ids, id_count, f.camera, f.region);
        const RasterTimes& t = f.rasterisers[m]->last_times();
        samples.add(std::string("raster_") + depth_test_names[m] + "_" + f.size.name(), t.total_ms());
        samples.add(std::string("raster_") + depth_test_names[m] + "_cover_" + f.size.name(), t.cover_ms);
        samples.add(std::string("raster_") + depth_test_names[m] + "_resolve_" + f.size.name(), t.resolve_ms);
      }
    }
    Stopwatch watch;
    rasterise_twin(hd_evaluation.camera_positions, rig.triangles, face_triangles, hd.camera, hd.region);
    samples.add("raster_twin_1920x1080", watch.elapsed_ms());
  }

  // Correctness beside the speed: every depth test's 1080p buffer against the twin.
  evaluator.evaluate(coefficients, pose, hd.camera);
  const VisibilityBuffer twin =
      rasterise_twin(hd_evaluation.camera_positions, rig.triangles, face_triangles, hd.camera, hd.region);
  json::Value check = {{"pixels", static_cast<long>(twin.triangle.size())}};
  long different_ids = 0;
  for (int m = 0; m < 3; ++m) {
    hd.rasterisers[m]->rasterise(evaluator.camera_positions(), triangles, ids, id_count, hd.camera, hd.region);
    const VisibilityBuffer device = hd.rasterisers[m]->read();
    long different = 0, covered = 0;
    for (std::size_t i = 0; i < device.triangle.size(); ++i) {
      different += device.triangle[i] != twin.triangle[i];
      covered += device.triangle[i] >= 0;
    }
    check["covered"] = covered;
    check[std::string("ids_different_from_twin_") + depth_test_names[m]] = different;
    different_ids += different;
  }

  Report report("render");
  report.set("device", context.device().platform + " / " + context.device().name);
  report.set("mesh", {{"rig", rig.name}, {"region", "face"}, {"triangles", id_count},
                      {"vertices", rig.vertex_count}, {"identity_modes", 0},
                      {"face_fraction_of_frame_height", 0.4}, {"fov_y_deg", fov_y_deg},
                      {"visibility_queries", static_cast<long>(landmarks.size())},
                      {"landmarks_visible", visible_landmarks}});
  report.set("method",
             "rounds of one run per case, " + std::to_string(kWarmup) + " warm-up rounds, medians (and minima) of " +
                 std::to_string(kRuns) +
                 "; *_ms of device stages from OpenCL profiling events, visibility_ms host wall clock (read back "
                 "camera positions + Embree refit + 68 queries), *_wall_ms around the calls (enqueue + waits); "
                 "twin single-threaded");
  const std::pair<double, double> ticks_after = cpu_ticks();
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  report.set("cpu_steal_fraction", (ticks_after.second - ticks_before.second) /
                                       std::max(ticks_after.first - ticks_before.first, 1.0));
  report.set("raster_twin_1920x1080_ms", samples.median("raster_twin_1920x1080"));
  // A ratio measured in the same rounds survives the machine's load better than the absolute figures.
  report.set("raster_speedup_over_twin_1920x1080",
             samples.median("raster_twin_1920x1080") / samples.median("raster_1920x1080"));
  report.set("check_1920x1080", check);

  json::Value hd_row;
  for (Frame& f : frames) {
    const std::string size = f.size.name();
    auto ms = [&](const std::string& stage) { return samples.median(stage + "_" + size); };
    const double raster = ms("raster"), whole = ms("rig_eval") + ms("normals") + raster + ms("shade");
    json::Value row = {{"size", size},
                       {"region", {f.region.x0, f.region.y0, f.region.x1, f.region.y1}},
                       {"region_pixels", f.region.pixel_count()},
                       {"rig_eval_ms", ms("rig_eval")},
                       {"normals_ms", ms("normals")},
                       {"raster_ms", raster},
                       {"raster_min_ms", samples.min("raster_" + size)},
                       {"raster_passes_ms", {{"project", ms("raster_project")}, {"bin", ms("raster_bin")},
                                             {"tile", ms("raster_tile")}}},
                       {"raster_atomic_min_ms", ms("raster_atomic_min")},
                       {"raster_atomic_min_min_ms", samples.min("raster_atomic_min_" + size)},
                       {"raster_atomic_min_passes_ms", {{"cover", ms("raster_atomic_min_cover")},
                                                        {"resolve", ms("raster_atomic_min_resolve")}}},
                       {"raster_cas_ms", ms("raster_cas")},
                       {"shade_ms", ms("shade")},
                       {"visibility_ms", ms("visibility")},
                       {"whole_ms", whole},
                       {"whole_with_visibility_ms", whole + ms("visibility")},
                       {"render_wall_ms", ms("render_wall")},
                       {"frame_wall_ms", ms("frame_wall")},
                       {"raster_megapixels_per_s", f.region.pixel_count() / raster * 1e-3},
                       {"raster_megatriangles_per_s", id_count / raster * 1e-3},
                       {"whole_megapixels_per_s", f.region.pixel_count() / whole * 1e-3},
                       {"whole_megatriangles_per_s", id_count / whole * 1e-3}};
    if (f.size.width == 1920) hd_row = row;
    report.add_row(row);
  }
  const double raster_hd = hd_row["raster_ms"].get<double>(), whole_hd = hd_row["whole_ms"].get<double>();
  report.set("whole_render_includes", "rig eval + normals + raster (tile binning) + shade, device time; "
                                      "whole_with_visibility adds the Embree stage (host)");
  report.set("raster_method",
             "tile binning (16x16 tiles, per-tile private keys, winners resolved in the tile pass): needs no 64-bit "
             "atomics, and its cost grows with pixels more slowly than the atomic depth tests' (one pass over a "
             "tile in cache instead of a region-sized clear, scattered atomics and a resolve pass reloading each "
             "winner's setup); it pays a fixed ~2.5 ms for binning, so at 640x480 the atomic tests are as fast or "
             "faster. Compare raster_ms with raster_atomic_min_ms / raster_cas_ms per row (same rounds)");
  report.set("targets", {{"raster_1920x1080_ms_at_most", kRasterTargetMs},
                         {"whole_1920x1080_ms_at_most", kWholeTargetMs},
                         {"raster_met", raster_hd <= kRasterTargetMs},
                         {"whole_met", whole_hd <= kWholeTargetMs}});
  report.print_table({"size", "region_pixels", "raster_ms", "raster_atomic_min_ms", "raster_cas_ms", "shade_ms",
                      "visibility_ms", "whole_ms", "frame_wall_ms", "raster_megapixels_per_s",
                      "raster_megatriangles_per_s"});
  std::cout << "1080p: rig eval " << hd_row["rig_eval_ms"].get<double>() << " ms, normals "
            << hd_row["normals_ms"].get<double>() << " ms, raster twin " << samples.median("raster_twin_1920x1080")
            << " ms; ids differing from the twin (all depth tests): " << different_ids << "\n"
            << "targets at 1920x1080: raster " << raster_hd << " ms (<= 15: "
            << (raster_hd <= kRasterTargetMs ? "met" : "not met") << "), whole " << whole_hd << " ms (<= 30: "
            << (whole_hd <= kWholeTargetMs ? "met" : "not met") << "); load average " << load_before << " -> "
            << load_average() << "\n";
  report.write(report_dir(argc, argv));
  return different_ids == 0 ? 0 : 1;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_render", facelab::bench::run, argc, argv);
}
