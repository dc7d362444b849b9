// bench_landmarks: ms per frame of the landmark plugins (dlib68, mediapipe478) through the plugin host, the
// detector and the landmarks separately, detect-every-frame (detector + landmarks from its box) against
// tracking mode (landmarks from the previous frame's points, no detector), at 640×480 and 1920×1080. The
// frames hold shared/images/astronaut.png scaled so that its face spans 35% of the frame height, moving a
// few pixels per frame so that tracking follows a moving face. Landmarks are timed for the detector's best box (one face).
//   bench_landmarks [--rig rig.json (unused)] [--out DIR] [--shared DIR]
// Target: mediapipe478 landmarks in tracking mode <= 15 ms per face and frame on 2 cores.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "facelab/error.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kFrames = 8;            // the moving face's sequence, cycled
constexpr int kWarmup = 3;
constexpr int kMinRuns = 5, kMaxRuns = 40;
constexpr double kBudgetMs = 4000;    // per measured case, after kMinRuns
constexpr double kTrackingTargetMs = 15.0;

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  RgbImageView view() const { return {width, height, std::size_t(width) * 3, rgb.data()}; }
};

// astronaut.png's face box (tests/plugins/mediapipe478/data/reference_faces.json), to scale it by.
constexpr double kFaceCentre[2] = {225.1, 127.9};
constexpr double kFaceHeight = 94.1;
constexpr double kFaceFraction = 0.35;  // of the frame height, as synthetic shots frame a face

// The frame with the face scaled to kFaceFraction of its height, centred and shifted by (dx, dy) pixels,
// the rest of the image around it and mid grey beyond.
Frame place_face(const cv::Mat& face, int width, int height, double dx, double dy) {
  const double s = kFaceFraction * height / kFaceHeight;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << s, 0, 0.5 * width + dx - s * kFaceCentre[0], 0, s,
                     0.5 * height + dy - s * kFaceCentre[1]);
  cv::Mat canvas;
  cv::warpAffine(face, canvas, m, cv::Size(width, height), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                 cv::Scalar(110, 110, 110));
  return Frame{width, height, std::vector<std::uint8_t>(canvas.data, canvas.data + canvas.total() * 3)};
}

// Process CPU time (all threads), ms: with the wall clock it says how much of the cores a case used, which
// survives a loaded machine better than the wall clock alone.
double cpu_ms() { return 1000.0 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct FrameTiming {
  Timing wall;
  double cpu_ms_per_frame = 0;
};

// Runs `once` (one frame) until kMaxRuns runs or kBudgetMs after kMinRuns; the median and minimum.
template <typename F>
FrameTiming time_frames(F once) {
  for (int i = 0; i < kWarmup; ++i) once(i);
  std::vector<double> samples;
  const Stopwatch total;
  const double cpu_start = cpu_ms();
  for (int i = 0; i < kMaxRuns && (i < kMinRuns || total.elapsed_ms() < kBudgetMs); ++i) {
    const Stopwatch one;
    once(kWarmup + i);
    samples.push_back(one.elapsed_ms());
  }
  return {summarise(samples), (cpu_ms() - cpu_start) / samples.size()};
}

int run(int argc, char** argv) {
  const std::string shared = argument(argc, argv, "--shared",
                                      std::getenv("FACELAB_TEST_SHARED") ? std::getenv("FACELAB_TEST_SHARED") : "../shared");
  PlateSource source;
  source.path = shared + "/images/astronaut.png";
  Plates image(source);
  const std::vector<std::uint8_t> pixels = image.frame_srgb8(image.first_frame());
  const cv::Mat face(image.height(), image.width(), CV_8UC3, const_cast<std::uint8_t*>(pixels.data()));

  const double load_before = load_average();
  std::vector<std::filesystem::path> search_path = default_plugin_search_path();
  search_path.push_back(FACELAB_BENCH_PLUGIN_DIR);
  const PluginHost host(search_path);
  Report report("landmarks");
  const std::vector<std::string> plugins{"dlib68", "mediapipe478"};
  const std::vector<std::array<int, 2>> sizes{{640, 480}, {1920, 1080}};
  double mediapipe_tracking_worst = 0, mediapipe_tracking_cpu_worst = 0;
  for (const std::string& plugin : plugins) {
    LandmarkDetector detector(host, plugin);
    for (const auto& size : sizes) {
      std::vector<Frame> frames;
      for (int i = 0; i < kFrames; ++i)
        frames.push_back(place_face(face, size[0], size[1], 6 * std::sin(0.8 * i), 3 * std::cos(0.8 * i)));
      auto frame = [&](int i) -> const Frame& { return frames[i % kFrames]; };
      const std::vector<FaceBox> first = detector.detect(frame(0).view());
      if (first.empty())
        throw Error(ErrorKind::kValidation, plugin + " finds no face in the " + std::to_string(size[0]) + "x" +
                                                std::to_string(size[1]) + " benchmark frame");

      // Detect every frame: the detector, then the landmarks from its best box on the same frame (the
      // plugin levels that crop with the detection it just made).
      std::vector<double> detect_ms, from_box_ms;
      const FrameTiming every_frame = time_frames([&](int i) {
        const Stopwatch detecting;
        const std::vector<FaceBox> found = detector.detect(frame(i).view());
        const double detected = detecting.elapsed_ms();
        if (found.empty()) return;
        const Stopwatch predicting;
        detector.predict(frame(i).view(), found.front());
        if (i >= kWarmup) detect_ms.push_back(detected), from_box_ms.push_back(predicting.elapsed_ms());
      });
      const Timing detect = summarise(detect_ms), from_box = summarise(from_box_ms);
      // Tracking mode: the landmarks from the previous frame's points alone.
      std::vector<float> previous = detector.predict(frame(0).view(), first.front()).points;
      int lost = 0;
      const FrameTiming tracking = time_frames([&](int i) {
        const LandmarkPrediction p = detector.predict(frame(i).view(), first.front(), &previous);
        if (p.presence && *p.presence < 0.5f) ++lost;
        previous = p.points;
      });
      const std::string name = std::to_string(size[0]) + "x" + std::to_string(size[1]);
      report.add_row({{"plugin", plugin},
                      {"size", name},
                      {"faces_detected", static_cast<long>(first.size())},
                      {"detector_ms", detect.median_ms},
                      {"detector_min_ms", detect.min_ms},
                      {"landmarks_from_box_ms", from_box.median_ms},
                      {"landmarks_tracking_ms", tracking.wall.median_ms},
                      {"landmarks_tracking_min_ms", tracking.wall.min_ms},
                      {"landmarks_tracking_cpu_ms", tracking.cpu_ms_per_frame},
                      {"detect_every_frame_ms", every_frame.wall.median_ms},
                      {"detect_every_frame_cpu_ms", every_frame.cpu_ms_per_frame},
                      {"tracking_mode_ms", tracking.wall.median_ms},
                      {"tracking_speedup", every_frame.wall.median_ms / tracking.wall.median_ms},
                      {"tracking_frames_lost", lost},
                      {"runs", std::min(every_frame.wall.runs, tracking.wall.runs)}});
      if (plugin == "mediapipe478") {
        mediapipe_tracking_worst = std::max(mediapipe_tracking_worst, tracking.wall.median_ms);
        mediapipe_tracking_cpu_worst = std::max(mediapipe_tracking_cpu_worst, tracking.cpu_ms_per_frame);
      }
    }
  }
  const double load_after = load_average();
  report.set("method",
             "one face per frame (astronaut.png scaled so that its face spans 35% of the frame height, moving up to 6 "
                 "px per frame over " +
                 std::to_string(kFrames) + " frames, cycled), through PluginHost/LandmarkDetector (the plugins' " +
                 "default configs); " + std::to_string(kWarmup) + " warm-up frames, then " +
                 std::to_string(kMinRuns) + "-" + std::to_string(kMaxRuns) +
                 " timed frames per case (wall clock, medians; *_cpu_ms: process CPU time of all threads per frame, "
                 "means); detect_every_frame = detector + landmarks from "
                 "its box; tracking_mode = landmarks from the previous frame's points, no detector call");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_after}});
  const bool met = mediapipe_tracking_worst <= kTrackingTargetMs;
  report.set("targets", {{"mediapipe478_tracking_ms_per_face_at_most", kTrackingTargetMs},
                         {"mediapipe478_tracking_worst_ms", mediapipe_tracking_worst},
                         {"met", met},
                         // The wall clock of a loaded machine overstates the cost; the CPU time bounds it
                         // from below: two idle cores cannot do a frame in less than half of it.
                         {"mediapipe478_tracking_cpu_ms_per_frame", mediapipe_tracking_cpu_worst},
                         {"mediapipe478_tracking_ms_lower_bound_on_2_idle_cores", 0.5 * mediapipe_tracking_cpu_worst}});
  report.print_table({"plugin", "size", "detector_ms", "landmarks_from_box_ms", "landmarks_tracking_ms",
                      "landmarks_tracking_cpu_ms", "detect_every_frame_ms", "tracking_speedup", "runs"});
  std::cout << "target: mediapipe478 landmarks in tracking mode <= " << kTrackingTargetMs << " ms/face/frame: "
            << mediapipe_tracking_worst << " ms (" << (met ? "met" : "not met") << "; CPU time "
            << mediapipe_tracking_cpu_worst << " ms per frame, so >= " << 0.5 * mediapipe_tracking_cpu_worst
            << " ms on 2 idle cores); load average " << load_before
            << " -> " << load_after << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_landmarks", facelab::bench::run, argc, argv);
}
