// bench_render: one frame of the solver's render on the ICT head (no identity modes): rig evaluation +
// normals, then the face region (≈ 18.5k triangles) rasterised over its bounding box with the face 40% of
// the frame height, at 640×480, 1280×720, 1920×1080 and 3840×2160, with the single-core twin as baseline.
//   bench_render [--rig rig.json] [--out DIR] [--device SPEC]
// Targets at 1920×1080: raster <= 15 ms, whole render <= 30 ms.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "facelab/compute.h"
#include "facelab/normals.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/visibility_buffer.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kWarmup = 3;
constexpr int kRuns = 20;
constexpr double kRasterTargetMs = 15.0;
constexpr double kWholeTargetMs = 30.0;

std::string argument(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return fallback;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1;
  in >> load;
  return load;
}

cl::Buffer device_copy(compute::Context& context, const std::vector<std::int32_t>& values) {
  cl_int status = CL_SUCCESS;
  std::vector<std::int32_t> copy = values;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, copy.size() * sizeof(std::int32_t),
                    copy.data(), &status);
  compute::check(status, "uploading a benchmark buffer");
  return buffer;
}

// A measurement repeated in rounds (each round runs every case once), so that load from other processes on
// this shared machine hits all cases alike.
struct Case {
  std::string name;
  std::function<double()> run_ms;
  std::vector<double> samples = {};
};

struct Size {
  int width, height;
};

int run(int argc, char** argv) {
  const double load_before = load_average();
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

  const Size sizes[] = {{640, 480}, {1280, 720}, {1920, 1080}, {3840, 2160}};
  struct Frame {
    Size size;
    Intrinsics camera;
    PixelRegion region;
    std::unique_ptr<Rasteriser> atomic_min, compare_exchange;
    std::vector<double> wall_ms = {};
  };
  std::vector<Frame> frames;
  for (const Size& s : sizes) {
    const Intrinsics camera = Intrinsics::from_fov_y(fov_y_deg, s.width, s.height);
    evaluator.evaluate(coefficients, pose, camera);
    const PixelRegion region = bounding_region(evaluator.read().pixels, face_vertices, s.width, s.height);
    frames.push_back({s, camera, region, std::make_unique<Rasteriser>(context, DepthTest::kAtomicMin),
                      std::make_unique<Rasteriser>(context, DepthTest::kCompareExchange)});
  }
  const Intrinsics hd = frames[2].camera;

  std::vector<Case> cases;
  cases.push_back({"rig_eval", [&] {
                     evaluator.evaluate(coefficients, pose, hd);
                     return evaluator.last_kernel_ms();
                   }});
  cases.push_back({"normals", [&] {
                     normals.compute(evaluator.camera_positions());
                     return normals.last_kernel_ms();
                   }});
  evaluator.evaluate(coefficients, pose, hd);
  const RigEvaluation hd_evaluation = evaluator.read();
  cases.push_back({"raster_twin_1080p", [&] {
                     Stopwatch watch;
                     rasterise_twin(hd_evaluation.camera_positions, rig.triangles, face_triangles, hd,
                                    frames[2].region);
                     return watch.elapsed_ms();
                   }});
  for (Frame& f : frames) {
    const std::string size = std::to_string(f.size.width) + "x" + std::to_string(f.size.height);
    // The rig is evaluated for this size first (pixels differ; camera positions do not).
    cases.push_back({"raster_" + size, [&] {
                       evaluator.evaluate(coefficients, pose, f.camera);
                       Stopwatch watch;
                       f.atomic_min->rasterise(evaluator.camera_positions(), triangles, ids, id_count, f.camera,
                                               f.region);
                       f.wall_ms.push_back(watch.elapsed_ms());
                       return f.atomic_min->last_kernel_ms();
                     }});
    cases.push_back({"raster_cas_" + size, [&] {
                       f.compare_exchange->rasterise(evaluator.camera_positions(), triangles, ids, id_count,
                                                     f.camera, f.region);
                       return f.compare_exchange->last_kernel_ms();
                     }});
  }

  for (int round = 0; round < kWarmup + kRuns; ++round)
    for (Case& c : cases) {
      const double ms = c.run_ms();
      if (round >= kWarmup) c.samples.push_back(ms);
    }
  auto median = [&](const std::string& name) {
    for (const Case& c : cases)
      if (c.name == name) return summarise(c.samples).median_ms;
    throw std::logic_error("no case " + name);
  };

  // Correctness beside the speed: the 1080p kernel buffer against the twin.
  evaluator.evaluate(coefficients, pose, hd);
  frames[2].atomic_min->rasterise(evaluator.camera_positions(), triangles, ids, id_count, hd, frames[2].region);
  const VisibilityBuffer device = frames[2].atomic_min->read();
  const VisibilityBuffer twin =
      rasterise_twin(hd_evaluation.camera_positions, rig.triangles, face_triangles, hd, frames[2].region);
  long different_ids = 0, covered = 0;
  for (std::size_t i = 0; i < device.triangle.size(); ++i) {
    different_ids += device.triangle[i] != twin.triangle[i];
    covered += device.triangle[i] >= 0;
  }

  const double rig_ms = median("rig_eval"), normals_ms = median("normals");
  Report report("render");
  report.set("device", context.device().platform + " / " + context.device().name);
  report.set("mesh", {{"rig", rig.name}, {"region", "face"}, {"triangles", id_count},
                      {"vertices", rig.vertex_count}, {"identity_modes", 0},
                      {"face_fraction_of_frame_height", 0.4}, {"fov_y_deg", fov_y_deg}});
  report.set("method", "rounds of one run per case, " + std::to_string(kWarmup) + " warm-up rounds, medians of " +
                           std::to_string(kRuns) + "; *_ms from OpenCL profiling events (raster: fill + cover + "
                           "resolve), raster_wall_ms around rasterise() (enqueue + wait); twin single-threaded");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  report.set("rig_eval_ms", rig_ms);
  report.set("normals_ms", normals_ms);
  report.set("raster_twin_1080p_ms", median("raster_twin_1080p"));
  report.set("check_1080p", {{"pixels", static_cast<long>(device.triangle.size())}, {"covered", covered},
                             {"ids_different_from_twin", different_ids}});

  json::Value hd_row;
  for (Frame& f : frames) {
    const std::string size = std::to_string(f.size.width) + "x" + std::to_string(f.size.height);
    const double raster_ms = median("raster_" + size);
    const double cas_ms = median("raster_cas_" + size);
    std::vector<double> wall(f.wall_ms.begin() + kWarmup, f.wall_ms.end());
    const double whole_ms = rig_ms + normals_ms + raster_ms;
    json::Value row = {{"size", size},
                       {"region", {f.region.x0, f.region.y0, f.region.x1, f.region.y1}},
                       {"region_pixels", f.region.pixel_count()},
                       {"raster_ms", raster_ms},
                       {"raster_wall_ms", summarise(wall).median_ms},
                       {"raster_cas_ms", cas_ms},
                       {"whole_ms", whole_ms},
                       {"megapixels_per_s", f.region.pixel_count() / raster_ms * 1e-3},
                       {"megatriangles_per_s", id_count / raster_ms * 1e-3}};
    if (f.size.width == 1920) hd_row = row;
    report.add_row(row);
  }
  const double raster_hd = hd_row["raster_ms"].get<double>(), whole_hd = hd_row["whole_ms"].get<double>();
  report.set("whole_render_includes", "rig eval + normals + raster (shading and Embree visibility not yet built)");
  report.set("targets", {{"raster_1080p_ms_at_most", kRasterTargetMs},
                         {"whole_1080p_ms_at_most", kWholeTargetMs},
                         {"raster_met", raster_hd <= kRasterTargetMs},
                         {"whole_met", whole_hd <= kWholeTargetMs}});
  report.print_table({"size", "region_pixels", "raster_ms", "raster_wall_ms", "raster_cas_ms", "whole_ms",
                      "megapixels_per_s", "megatriangles_per_s"});
  std::cout << "rig eval " << rig_ms << " ms, normals " << normals_ms << " ms, raster twin (1080p) "
            << median("raster_twin_1080p") << " ms; 1080p ids differing from the twin: " << different_ids << "\n"
            << "targets at 1920x1080: raster " << raster_hd << " ms (<= 15: "
            << (raster_hd <= kRasterTargetMs ? "met" : "not met") << "), whole " << whole_hd << " ms (<= 30: "
            << (whole_hd <= kWholeTargetMs ? "met" : "not met") << ")\n";
  report.write(report_dir(argc, argv));
  return different_ids == 0 ? 0 : 1;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_render", facelab::bench::run, argc, argv);
}
