// bench_landmarks: ms per frame of the landmark plugins (dlib68, mediapipe478) through the plugin host, the
// detector and the landmarks separately, detect-every-frame (detector + landmarks from its box) against
// tracking mode (landmarks from the previous frame's points, no detector), at 640×480 and 1920×1080. The
// frames hold shared/images/astronaut.png's face scaled to 90% of the frame height, moving a few pixels per
// frame so that tracking follows a moving face.
//   bench_landmarks [--rig rig.json (unused)] [--out DIR] [--shared DIR]
// Target: mediapipe478 landmarks in tracking mode <= 15 ms per face and frame on 2 cores.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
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

struct Frame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  RgbImageView view() const { return {width, height, std::size_t(width) * 3, rgb.data()}; }
};

// The face image scaled to 90% of the frame height on a mid-grey frame, shifted by (dx, dy) pixels.
Frame place_face(const cv::Mat& face, int width, int height, int dx, int dy) {
  const int side = static_cast<int>(0.9 * height);
  cv::Mat scaled;
  cv::resize(face, scaled, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(110, 110, 110));
  const int x = (width - side) / 2 + dx, y = (height - side) / 2 + dy;
  scaled.copyTo(canvas(cv::Rect(x, y, side, side)));
  Frame frame{width, height, std::vector<std::uint8_t>(canvas.data, canvas.data + canvas.total() * 3)};
  return frame;
}

// Runs `once` (one frame) until kMaxRuns runs or kBudgetMs after kMinRuns; the median and minimum.
template <typename F>
Timing time_frames(F once) {
  for (int i = 0; i < kWarmup; ++i) once(i);
  std::vector<double> samples;
  const Stopwatch total;
  for (int i = 0; i < kMaxRuns && (i < kMinRuns || total.elapsed_ms() < kBudgetMs); ++i) {
    const Stopwatch one;
    once(kWarmup + i);
    samples.push_back(one.elapsed_ms());
  }
  return summarise(samples);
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
  const PluginHost host;
  Report report("landmarks");
  const std::vector<std::string> plugins{"dlib68", "mediapipe478"};
  const std::vector<std::array<int, 2>> sizes{{640, 480}, {1920, 1080}};
  double mediapipe_tracking_worst = 0;
  for (const std::string& plugin : plugins) {
    LandmarkDetector detector(host, plugin);
    for (const auto& size : sizes) {
      std::vector<Frame> frames;
      for (int i = 0; i < kFrames; ++i)
        frames.push_back(place_face(face, size[0], size[1], static_cast<int>(std::lround(6 * std::sin(0.8 * i))),
                                    static_cast<int>(std::lround(3 * std::cos(0.8 * i)))));
      auto frame = [&](int i) -> const Frame& { return frames[i % kFrames]; };
      const std::vector<FaceBox> first = detector.detect(frame(0).view());
      if (first.size() != 1)
        throw Error(ErrorKind::kValidation, plugin + " finds " + std::to_string(first.size()) +
                                                " faces in the benchmark frame instead of 1");

      std::vector<FaceBox> boxes(kFrames);
      const Timing detect = time_frames([&](int i) {
        const std::vector<FaceBox> found = detector.detect(frame(i).view());
        if (!found.empty()) boxes[i % kFrames] = found.front();
      });
      const Timing from_box = time_frames([&](int i) { detector.predict(frame(i).view(), boxes[i % kFrames]); });
      const Timing every_frame = time_frames([&](int i) {
        const std::vector<FaceBox> found = detector.detect(frame(i).view());
        if (!found.empty()) detector.predict(frame(i).view(), found.front());
      });
      std::vector<float> previous = detector.predict(frame(0).view(), boxes[0]).points;
      int lost = 0;
      const Timing tracking = time_frames([&](int i) {
        const LandmarkPrediction p = detector.predict(frame(i).view(), boxes[i % kFrames], &previous);
        if (p.presence && *p.presence < 0.5f) ++lost;
        previous = p.points;
      });
      const std::string name = std::to_string(size[0]) + "x" + std::to_string(size[1]);
      report.add_row({{"plugin", plugin},
                      {"size", name},
                      {"detector_ms", detect.median_ms},
                      {"detector_min_ms", detect.min_ms},
                      {"landmarks_from_box_ms", from_box.median_ms},
                      {"landmarks_tracking_ms", tracking.median_ms},
                      {"landmarks_tracking_min_ms", tracking.min_ms},
                      {"detect_every_frame_ms", every_frame.median_ms},
                      {"tracking_mode_ms", tracking.median_ms},
                      {"tracking_speedup", every_frame.median_ms / tracking.median_ms},
                      {"tracking_frames_lost", lost},
                      {"runs", std::min({detect.runs, from_box.runs, every_frame.runs, tracking.runs})}});
      if (plugin == "mediapipe478") mediapipe_tracking_worst = std::max(mediapipe_tracking_worst, tracking.median_ms);
    }
  }
  const double load_after = load_average();
  report.set("method",
             "one face per frame (astronaut.png scaled to 90% of the frame height, moving up to 6 px per frame over " +
                 std::to_string(kFrames) + " frames, cycled), through PluginHost/LandmarkDetector (the plugins' " +
                 "default configs); " + std::to_string(kWarmup) + " warm-up frames, then " +
                 std::to_string(kMinRuns) + "-" + std::to_string(kMaxRuns) +
                 " timed frames per case (wall clock, medians); detect_every_frame = detector + landmarks from "
                 "its box; tracking_mode = landmarks from the previous frame's points, no detector call");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_after}});
  const bool met = mediapipe_tracking_worst <= kTrackingTargetMs;
  report.set("targets", {{"mediapipe478_tracking_ms_per_face_at_most", kTrackingTargetMs},
                         {"mediapipe478_tracking_worst_ms", mediapipe_tracking_worst},
                         {"met", met}});
  report.print_table({"plugin", "size", "detector_ms", "landmarks_from_box_ms", "landmarks_tracking_ms",
                      "detect_every_frame_ms", "tracking_mode_ms", "tracking_speedup", "runs"});
  std::cout << "target: mediapipe478 landmarks in tracking mode <= " << kTrackingTargetMs << " ms/face/frame: "
            << mediapipe_tracking_worst << " ms (" << (met ? "met" : "not met") << "); load average " << load_before
            << " -> " << load_after << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_landmarks", facelab::bench::run, argc, argv);
}
