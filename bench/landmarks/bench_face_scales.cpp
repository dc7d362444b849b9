// bench_face_scales: finding faces of every size in 1920×1080 plates with the mediapipe478 plugin (and dlib68
// beside it), through the plugin host, on group plates made here (tests/plugins/mediapipe478/group_plate.h:
// the shared photographs' faces pasted over texture):
//   - detection ms per frame: whole frame only (the 128 px letterbox, the plugin before multi-scale search),
//     at every scale (the pyramid in tiles, the default), and hint-first (one region around a known face);
//   - ms per tracking frame through FaceFinder on a moving face (the host's policy: tracking mode, regions
//     when a face is lost, the whole frame on the first frame and every 30 frames);
//   - recall and false positives by face width (24, 32, 48, 64, 96 px), sharp and defocused (σ = width/30).
//   bench_face_scales [--out DIR] [--shared DIR]
// Targets (issue 13): every-scale detection <= 40 ms per 1920×1080 frame on 2 cores; hint-first tracking
// frames no dearer than tracking mode alone (12.9 ms per face in bench/reports/landmarks.json).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include "facelab/error.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/tracks.h"
#include "group_plate.h"
#include "support/report.h"

namespace facelab::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr int kRuns = 7;
constexpr double kEveryScaleTargetMs = 40.0;
constexpr double kTrackingTodayMs = 12.9;

// The photographs and their faces' detector boxes (tests/plugins/mediapipe478/data/reference_faces.json).
struct Photo {
  const char* name;
  std::array<float, 4> box;
};
constexpr Photo kPhotos[] = {{"astronaut.png", {178.07f, 80.91f, 272.14f, 174.98f}},
                             {"obama.jpg", {347.12f, 141.53f, 623.79f, 417.0f}},
                             {"biden.jpg", {419.12f, 253.16f, 738.61f, 570.75f}}};

double cpu_ms() { return 1000.0 * static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

RgbImageView view(const test::RgbPlate& p) { return {p.width, p.height, std::size_t(p.width) * 3, p.rgb.data()}; }

struct Placed {
  std::array<float, 4> box;
};

// A plate with `count` faces of one width (photos in turn) on a grid, blurred by `sigma`.
test::RgbPlate group(const std::vector<test::RgbPlate>& photos, float width, float sigma, int count, unsigned seed,
                     std::vector<std::array<float, 4>>* boxes) {
  test::RgbPlate plate = test::textured_background(kWidth, kHeight, seed);
  const int columns = 6;
  for (int i = 0; i < count; ++i) {
    const float x = 120 + 290 * float(i % columns) + 23 * float(seed % 5), y = 100 + 320 * float(i / columns);
    boxes->push_back(test::paste_face(plate, photos[i % 3], kPhotos[i % 3].box, width, x, y, sigma));
  }
  return plate;
}

// Detections matching a placed face: centre within 20 % of its width, width within 20 %.
bool matches(const FaceBox& f, const std::array<float, 4>& b) {
  const double w = b[2] - b[0];
  return std::abs(0.5 * (f.x0 + f.x1 - b[0] - b[2])) <= 0.2 * w && std::abs(0.5 * (f.y0 + f.y1 - b[1] - b[3])) <= 0.2 * w &&
         std::abs((f.x1 - f.x0) - w) <= 0.2 * w;
}

template <typename F>
std::pair<Timing, double> timed(F once) {
  once();
  std::vector<double> samples;
  const double cpu = cpu_ms();
  for (int i = 0; i < kRuns; ++i) {
    const Stopwatch s;
    once();
    samples.push_back(s.elapsed_ms());
  }
  return {summarise(samples), (cpu_ms() - cpu) / kRuns};
}

int run(int argc, char** argv) {
  const std::string shared = argument(argc, argv, "--shared",
                                      std::getenv("FACELAB_TEST_SHARED") ? std::getenv("FACELAB_TEST_SHARED") : "../shared");
  std::vector<test::RgbPlate> photos;
  for (const Photo& p : kPhotos) {
    PlateSource source;
    source.path = shared + "/images/" + p.name;
    Plates image(source);
    photos.push_back({image.width(), image.height(), image.frame_srgb8(image.first_frame())});
  }
  const double load_before = load_average();
  std::vector<std::filesystem::path> search_path = default_plugin_search_path();
  search_path.push_back(FACELAB_BENCH_PLUGIN_DIR);
  const PluginHost host(search_path);
  Report report("landmarks_scales");

  // Detection cost per frame: one 64 px face, and a group of 18 faces of 36-64 px.
  json::Value whole_only = json::Value::object();
  whole_only["min_face_px"] = 100000;  // the pyramid's letterbox level alone
  json::Value from_48 = json::Value::object();
  from_48["min_face_px"] = 48;  // a finest level of 0.375 instead of 0.5
  double every_scale_ms = 0, every_scale_cpu = 0, hint_ms = 0;
  for (const char* plugin : {"mediapipe478", "dlib68"}) {
    const bool mediapipe = std::string(plugin) == "mediapipe478";
    LandmarkDetector every_scale(host, plugin);
    LandmarkDetector whole(host, plugin, mediapipe ? whole_only : json::Value::object());
    LandmarkDetector every_scale_48(host, plugin, mediapipe ? from_48 : json::Value::object());
    std::vector<std::array<float, 4>> one_box, group_boxes;
    const test::RgbPlate one = group(photos, 64, 0, 1, 3, &one_box);
    test::RgbPlate many = test::textured_background(kWidth, kHeight, 5);
    for (int i = 0; i < 18; ++i)
      group_boxes.push_back(test::paste_face(many, photos[i % 3], kPhotos[i % 3].box, 36 + 4 * float(i % 8),
                                             120 + 290 * float(i % 6), 100 + 320 * float(i / 6), 0));
    const std::array<float, 4>& b = one_box[0];
    const double half = 1.6 * (b[2] - b[0]), cx = 0.5 * (b[0] + b[2]), cy = 0.5 * (b[1] + b[3]);
    const FaceBox region{cx - half, cy - half, cx + half, cy + half, 1};
    struct Case {
      const char* name;
      LandmarkDetector* detector;
      const test::RgbPlate* plate;
      bool region;
      std::size_t faces;
    };
    std::vector<Case> cases = {{"whole_frame", &whole, &one, false, 1},
                               {"hint_region", &every_scale, &one, true, 1}};
    if (mediapipe) {
      cases.push_back({"every_scale", &every_scale, &one, false, 1});
      cases.push_back({"every_scale_18_faces", &every_scale, &many, false, 18});
      cases.push_back({"every_scale_from_48_px", &every_scale_48, &one, false, 1});
    }
    for (const Case& c : cases) {
      std::size_t found = 0;
      const auto [t, cpu] = timed([&] {
        found = c.region ? c.detector->detect(view(*c.plate), region).size() : c.detector->detect(view(*c.plate)).size();
      });
      report.add_row({{"case", std::string("detect_") + c.name},
                      {"plugin", plugin},
                      {"ms_per_frame", t.median_ms},
                      {"min_ms", t.min_ms},
                      {"cpu_ms_per_frame", cpu},
                      {"faces_placed", static_cast<long>(c.faces)},
                      {"faces_found", static_cast<long>(found)}});
      if (mediapipe && std::string(c.name) == "every_scale") every_scale_ms = t.median_ms, every_scale_cpu = cpu;
      if (mediapipe && std::string(c.name) == "hint_region") hint_ms = t.median_ms;
    }
  }

  // Tracking frames through FaceFinder: a 96 px face moving a few px per frame over 40 frames.
  double tracking_ms = 0, tracking_baseline_ms = 0;
  {
    LandmarkDetector detector(host, "mediapipe478");
    FaceFinder finder(detector, {});
    std::vector<double> samples;
    std::vector<std::array<float, 4>> boxes;
    double cpu = 0;
    int frames_with_face = 0;
    for (int frame = 1; frame <= 40; ++frame) {
      boxes.clear();
      test::RgbPlate plate = test::textured_background(kWidth, kHeight, 21);
      boxes.push_back(test::paste_face(plate, photos[1], kPhotos[1].box, 96, 900 + 4 * float(frame), 500 + 2 * float(frame % 7), 0));
      const Stopwatch s;
      const double cpu_before = cpu_ms();
      const std::vector<FaceLandmarks> faces = finder.find(frame, view(plate));
      if (frame > 1 && frame % 30 != 1) samples.push_back(s.elapsed_ms()), cpu += cpu_ms() - cpu_before;
      frames_with_face += faces.size() == 1;
    }
    const Timing t = summarise(samples);
    tracking_ms = t.median_ms;
    // The baseline in the same run: tracking mode alone (what every tracking frame cost before, without the
    // whole-frame detector call facelab_batch landmarks made on each frame).
    std::vector<double> baseline;
    double baseline_cpu = 0;
    {
      test::RgbPlate plate = test::textured_background(kWidth, kHeight, 21);
      boxes.clear();
      boxes.push_back(test::paste_face(plate, photos[1], kPhotos[1].box, 96, 900, 500, 0));
      const FaceBox box{boxes[0][0], boxes[0][1], boxes[0][2], boxes[0][3], 1};
      std::vector<float> previous = detector.predict(view(plate), box).points;
      for (int i = 0; i < 20; ++i) {
        const Stopwatch s;
        const double cpu_before = cpu_ms();
        previous = detector.predict(view(plate), box, &previous).points;
        baseline.push_back(s.elapsed_ms());
        baseline_cpu += cpu_ms() - cpu_before;
      }
    }
    const Timing base = summarise(baseline);
    tracking_baseline_ms = base.median_ms;
    report.add_row({{"case", "tracking_mode_predict_alone"},
                    {"plugin", "mediapipe478"},
                    {"ms_per_frame", base.median_ms},
                    {"min_ms", base.min_ms},
                    {"cpu_ms_per_frame", baseline_cpu / 20}});
    report.add_row({{"case", "face_finder_tracking_frames"},
                    {"plugin", "mediapipe478"},
                    {"ms_per_frame", t.median_ms},
                    {"min_ms", t.min_ms},
                    {"cpu_ms_per_frame", cpu / double(samples.size())},
                    {"frames_with_one_face", frames_with_face},
                    {"frames", 40},
                    {"whole_frame_searches", finder.full_searches()},
                    {"region_searches", finder.region_searches()}});
  }

  // Recall by face width.
  json::Value recall = json::Value::array();
  for (const float width : {24.f, 32.f, 48.f, 64.f, 96.f})
    for (const float blur : {0.f, width / 30}) {
      LandmarkDetector every_scale(host, "mediapipe478");
      LandmarkDetector whole(host, "mediapipe478", whole_only);
      int placed = 0, found_every = 0, found_whole = 0, false_every = 0, false_whole = 0;
      for (unsigned seed = 1; seed <= 2; ++seed) {
        std::vector<std::array<float, 4>> boxes;
        const test::RgbPlate plate = group(photos, width, blur, 18, 30 + seed, &boxes);
        placed += int(boxes.size());
        for (auto [detector, found, wrong] :
             {std::tuple{&every_scale, &found_every, &false_every}, std::tuple{&whole, &found_whole, &false_whole}}) {
          const std::vector<FaceBox> detected = detector->detect(view(plate));
          for (const auto& b : boxes)
            *found += std::any_of(detected.begin(), detected.end(), [&](const FaceBox& f) { return matches(f, b); });
          for (const FaceBox& f : detected)
            *wrong += std::none_of(boxes.begin(), boxes.end(), [&](const auto& b) { return matches(f, b); });
        }
      }
      report.add_row({{"case", "recall"},
                      {"plugin", "mediapipe478"},
                      {"face_width_px", width},
                      {"blur_sigma_px", blur},
                      {"faces_placed", placed},
                      {"recall_every_scale", double(found_every) / placed},
                      {"false_positives_every_scale", false_every},
                      {"recall_whole_frame", double(found_whole) / placed},
                      {"false_positives_whole_frame", false_whole}});
    }
  const double load_after = load_average();
  report.set("method",
             "1920x1080 plates of smooth colour noise with the shared photographs' faces pasted at known places "
             "(soft elliptical matte; defocus: a Gaussian of sigma = width/30 px over each head), through "
             "PluginHost/LandmarkDetector; detection: 1 warm-up then " + std::to_string(kRuns) +
             " timed calls (wall-clock medians, process CPU time per call), whole_frame = mediapipe478 with "
             "min_face_px 100000 (only its 128 px letterbox, as before multi-scale search), every_scale = the "
             "default config, hint_region = one detect on a square 3.2x the face box around it (FaceFinder's "
             "region); tracking frames: FaceFinder on a 96 px face moving 2-4 px per frame, frames 2-40 but "
             "31 (its periodic whole-frame search), against tracking_mode_predict_alone (predict from the previous "
             "points, 20 calls on one frame: the baseline of the same run); recall: 18 faces of one width per plate, 2 plates, a face "
             "found when a box lies within 20% of its width (centre and width)");
  report.set("load_average_1min", {{"before", load_before}, {"after", load_after}});
  report.set("targets", {{"every_scale_ms_per_1080p_frame_at_most", kEveryScaleTargetMs},
                         {"every_scale_ms", every_scale_ms},
                         {"every_scale_cpu_ms", every_scale_cpu},
                         // Two idle cores cannot do a frame in less than half its CPU time.
                         {"every_scale_ms_lower_bound_on_2_idle_cores", 0.5 * every_scale_cpu},
                         {"every_scale_met", every_scale_ms <= kEveryScaleTargetMs},
                         {"hint_region_detect_ms", hint_ms},
                         {"tracking_frame_ms_at_most", kTrackingTodayMs},
                         {"tracking_frame_ms", tracking_ms},
                         {"tracking_mode_predict_alone_ms_same_run", tracking_baseline_ms},
                         {"tracking_frame_over_predict_alone", tracking_ms / tracking_baseline_ms},
                         {"tracking_met", tracking_ms <= kTrackingTodayMs}});
  report.print_table({"case", "plugin", "ms_per_frame", "cpu_ms_per_frame", "faces_found", "face_width_px",
                      "blur_sigma_px", "recall_every_scale", "false_positives_every_scale", "recall_whole_frame"});
  std::cout << "load average " << load_before << " -> " << load_after << "\n";
  report.write(report_dir(argc, argv));
  return 0;
}

}  // namespace
}  // namespace facelab::bench

int main(int argc, char** argv) {
  return facelab::bench::run_main("bench_face_scales", facelab::bench::run, argc, argv);
}
