// bench_landmark_init: Ceres landmark init on the ICT rig from synthetic iBUG-68 landmarks (projected rig
// vertices of a random actor over a head turn, 0.3 px noise, 640×480): the PnP first guess, the joint
// keyframe solve (poses, weights, 50 identity modes) and the per-frame init from the neighbour.
//   bench_landmark_init [--rig rig.json] [--out DIR]
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "facelab/landmark_init.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/synth.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kIdentityModes = 50;
constexpr int kFrames = 48;
constexpr int kRuns = 5;
constexpr double kPi = 3.14159265358979323846;

struct Performance {
  std::vector<Pose> poses;
  std::vector<LandmarkObservation> frames;
};

// A head turn from −30° to 30° yaw with a slow nod, a smile and a jaw opening that come and go.
Performance synthetic_performance(const Rig& rig, const Intrinsics& camera) {
  std::mt19937 random(1);
  std::normal_distribution<double> identity_draw(0, rig.identity_weight_stddev);
  RigCoefficients coefficients;
  for (int m = 0; m < kIdentityModes; ++m) coefficients.identity.push_back(static_cast<float>(identity_draw(random)));
  std::normal_distribution<float> noise(0, 0.3f);
  const Vec3 framing = framing_translation(rig, camera, 0.35);
  Performance performance;
  for (int f = 0; f < kFrames; ++f) {
    const double s = f / (kFrames - 1.0);
    Pose pose;
    pose.rotation = {0.1 * std::sin(2 * kPi * s), (-30 + 60 * s) * kPi / 180, 0};
    pose.translation = framing;
    coefficients.expressions.assign(rig.expression_count(), 0.0f);
    coefficients.expressions[rig.expression_index("mouthSmile_L")] = static_cast<float>(0.5 * std::sin(kPi * s));
    coefficients.expressions[rig.expression_index("mouthSmile_R")] = static_cast<float>(0.5 * std::sin(kPi * s));
    coefficients.expressions[rig.expression_index("jawOpen")] = static_cast<float>(0.3 * (1 - std::cos(2 * kPi * s)));
    const RigEvaluation gt = evaluate_rig_twin(rig, kIdentityModes, coefficients, pose, camera,
                                               rig.landmarks.at("ibug68"));
    LandmarkObservation frame;
    frame.frame = f + 1;
    for (float p : gt.pixels) frame.points.push_back(p + noise(random));
    frame.confidence.assign(gt.pixels.size() / 2, 1.0f);
    performance.poses.push_back(pose);
    performance.frames.push_back(std::move(frame));
  }
  return performance;
}

int run(int argc, char** argv) {
  const double load_before = load_average();
  RigLoadOptions options;
  options.identity_modes = kIdentityModes;
  const Rig rig = load_rig(argument(argc, argv, "--rig", "assets/ict-facekit/rig.json"), options);
  const Intrinsics camera = Intrinsics::from_fov_y(30, 640, 480);
  const Performance performance = synthetic_performance(rig, camera);
  const LandmarkInitOptions init_options;
  LandmarkInitializer init(rig, camera, LandmarkCorrespondence::from_vertex_set(rig, "ibug68"), init_options);

  std::vector<LandmarkObservation> keyframes;
  for (int k = 0; k < init_options.max_keyframes; ++k)
    keyframes.push_back(performance.frames[k * (kFrames - 1) / (init_options.max_keyframes - 1)]);

  std::vector<double> guess_ms, visibility_ms, keyframe_ms, track_ms, worst_rotation;
  for (int round = 0; round < kRuns; ++round) {
    for (const LandmarkObservation& frame : keyframes) {
      Stopwatch watch;
      init.first_guess(frame);
      guess_ms.push_back(watch.elapsed_ms());
    }
    for (const Pose& pose : performance.poses) {
      Stopwatch watch;
      init.visible(pose, std::vector<double>(rig.expression_count(), 0.0));
      visibility_ms.push_back(watch.elapsed_ms());
    }
    init.set_identity({});
    Stopwatch keyframe_watch;
    const std::vector<LandmarkFrameInit> solved = init.solve_keyframes(keyframes);
    keyframe_ms.push_back(keyframe_watch.elapsed_ms() / keyframes.size());
    LandmarkFrameInit previous = solved.front();
    double worst = 0;
    for (const LandmarkObservation& frame : performance.frames) {
      Stopwatch watch;
      previous = init.track(frame, previous);
      track_ms.push_back(watch.elapsed_ms());
      worst = std::max(worst, rotation_difference_deg(previous.pose, performance.poses[frame.frame - 1]));
    }
    worst_rotation.push_back(worst);
  }

  Report report("landmark_init");
  report.set("rig", {{"vertices", rig.vertex_count}, {"expressions", rig.expression_count()},
                     {"identity_modes", kIdentityModes}, {"landmarks", 68}});
  report.set("method", "synthetic iBUG-68 landmarks (projected rig vertices, 0.3 px noise, 640x480, yaw -30..30 "
                       "deg over " + std::to_string(kFrames) + " frames), " + std::to_string(kRuns) +
                       " rounds; keyframe_per_frame = the joint solve of " + std::to_string(keyframes.size()) +
                       " keyframes with the identity (PnP and " + std::to_string(init_options.visibility_rounds) +
                       " visibility rounds included) / keyframes; track_per_frame = track() from the previous "
                       "frame (one visibility evaluation + up to " + std::to_string(init_options.frame_iterations) +
                       " iterations); visibility = deforming the whole mesh and the Embree refit and queries; "
                       "single thread");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_average()}});
  const auto row = [&](const std::string& name, const std::vector<double>& samples) {
    const Timing t = summarise(samples);
    report.add_row({{"case", name}, {"median_ms", t.median_ms}, {"min_ms", t.min_ms}, {"mean_ms", t.mean_ms},
                    {"runs", t.runs}});
  };
  row("pnp_first_guess", guess_ms);
  row("visibility", visibility_ms);
  row("keyframe_per_frame", keyframe_ms);
  row("track_per_frame", track_ms);
  report.set("worst_rotation_error_deg", *std::max_element(worst_rotation.begin(), worst_rotation.end()));
  report.print_table({"case", "median_ms", "min_ms", "mean_ms", "runs"});
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_landmark_init", facelab::bench::run, argc, argv);
}
