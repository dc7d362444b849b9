#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "arguments.h"
#include "commands.h"
#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/landmarks_file.h"
#include "facelab/log.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/shot.h"
#include "facelab/tracks.h"
#include "landmark_init_stage.h"

namespace facelab::cli {

namespace fs = std::filesystem;

namespace {
constexpr const char* kHelp = R"(usage: facelab_batch landmarks SHOT|PLATE --plugin NAME --out DIR [options]

Runs a landmark plugin on every frame: finds the faces, predicts each face's landmarks (from the previous
frame's points where the face was there before: tracking mode), links the faces into one track per actor
over the frames, and writes DIR/landmarks.json (facelab.landmarks/1, which the 'file' plugin reads back)
and DIR/overlays/frame.NNNN.png with the boxes, points and actor names. PLATE is an image, an image
sequence (plate.%04d.png) or a movie.
Faces: those of the frame before are followed first (tracking mode while the plugin says the face is still
there, else searched for in a region around where they were going); an actor's hint box is searched on its
frame before the whole frame; the whole frame is searched on the first frame, whenever a face was lost or
fewer faces are followed than the shot has actors, and every 30 frames. A face searched in a region is seen
by the plugin at the size the region gives it (small faces enlarged from the plate).
Actors: a SHOT's actors, each found from its hint box (on any frame) or, without one, from left to right on
the first frame where all are seen; for a PLATE, face1, face2, ... from left to right. Each face's 'track'
is the id of its unbroken track, 'actor' the actor it belongs to (null for a face no actor took). Frames
where an actor has no face are listed per actor, for the solve to mark no_face.
With --init (a SHOT only), each actor's landmarks then go through the landmark init (PnP, then Ceres on
keyframes and every other frame from its neighbour) into DIR/init.json (facelab.solution/1): per frame a
head pose, expression weights and the landmark error, or the status no_face / failed; the identity solved
for an 'unknown' actor, reused from the solution a known actor names. 'facelab_batch render SHOT
--solution DIR/init.json' shows it over the plates.

  --plugin NAME     the landmark plugin (see 'facelab_batch plugins'); default for a SHOT: the plugin
                    its first actor's 'landmarks' names
  --out DIR         where landmarks.json and overlays/ go
  --frames A-B      inclusive plate frame range (default: the shot's frames, or the whole plate)
  --config JSON     the plugin's config object (default: the shot actor's 'landmarks' object when its
                    plugin is NAME, else {}); a relative "path" in it is relative to the shot's folder, or
                    to the current folder for a plate or a --config given here
  --progress N      log progress every N frames (default 10)
  --no-overlays     write landmarks.json only
  --init            also write DIR/init.json, the initial solution from the landmarks
  --embedding FILE  with --init: where the plugin's landmarks sit on the rig (facelab.landmark_embedding/1);
                    default: the one 'facelab_batch rig calibrate-landmarks RIG --plugin NAME' cached for
                    the rig and plugin, else (ibug68 only, with a warning) rig.json's ibug68 vertices
)";

// A person checks these: small plates are enlarged (nearest neighbour) so that 68 points stay apart.
void write_overlay(const fs::path& path, const std::vector<std::uint8_t>& rgb, int width, int height,
                   const std::vector<FaceLandmarks>& faces, int dims) {
  const int scale = std::max(1, 720 / std::max(width, height));
  cv::Mat image(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  if (scale > 1) cv::resize(bgr, bgr, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const int long_side = std::max(bgr.cols, bgr.rows);
  const int thickness = std::max(1, long_side / 500);
  // Continuous coordinates (DESIGN.md §4) to OpenCV's pixel-centre indices, at 16× sub-pixel precision.
  constexpr int kShift = 4;
  auto at = [&](double u, double v) {
    return cv::Point(static_cast<int>(std::lround((u * scale - 0.5) * (1 << kShift))),
                     static_cast<int>(std::lround((v * scale - 0.5) * (1 << kShift))));
  };
  for (const auto& face : faces) {
    const cv::Scalar box_colour(0, 200, 255), point_colour(80, 255, 80);
    cv::rectangle(bgr, at(face.box[0], face.box[1]), at(face.box[2], face.box[3]), box_colour, thickness,
                  cv::LINE_AA, kShift);
    for (std::size_t i = 0; i + 1 < face.points.size(); i += dims) {
      if (!std::isfinite(face.points[i])) continue;
      cv::circle(bgr, at(face.points[i], face.points[i + 1]), (thickness + 1) << kShift, point_colour, -1,
                 cv::LINE_AA, kShift);
    }
    const cv::Point corner(static_cast<int>(face.box[0] * scale),
                           std::max(12 * thickness, static_cast<int>(face.box[1] * scale) - 4 * thickness));
    const std::string label = face.actor ? *face.actor : "? (track " + std::to_string(face.track) + ")";
    cv::putText(bgr, label, corner, cv::FONT_HERSHEY_SIMPLEX, 0.5 * thickness, box_colour, thickness, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(ErrorKind::kIo, "cannot encode the overlay").file(path.string());
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

// "1-3, 7, 9-10": sorted numbers as ranges.
std::string frame_list(const std::vector<int>& numbers) {
  std::string text;
  for (std::size_t i = 0; i < numbers.size();) {
    std::size_t j = i;
    while (j + 1 < numbers.size() && numbers[j + 1] == numbers[j] + 1) ++j;
    text += (text.empty() ? "" : ", ") + std::to_string(numbers[i]) + (j > i ? "-" + std::to_string(numbers[j]) : "");
    i = j + 1;
  }
  return text;
}

}  // namespace

int run_landmarks(const std::vector<std::string>& args, const GlobalOptions&) {
  const Arguments a(args, {"plugin", "out", "frames", "config", "progress", "embedding"},
                    {"no-overlays", "init", "help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const fs::path input = a.one_positional("SHOT or PLATE");
  std::optional<std::string> plugin = a.value("plugin");
  const auto out = a.value("out");
  if (!out) throw Error(ErrorKind::kUsage, "landmarks needs --out DIR");
  const int progress = a.int_or("progress", 10);
  const auto embedding = a.value("embedding");
  if (embedding && !a.flag("init")) throw Error(ErrorKind::kUsage, "--embedding is an option of --init");

  PlateSource source;
  std::optional<std::array<int, 2>> frames;
  std::optional<std::vector<TrackedActor>> actors;
  std::optional<Shot> shot;
  json::Value config = json::Value::object();
  fs::path config_dir = fs::current_path();
  if (input.extension() == ".json") {
    shot = read_shot(input);
    source = shot->plates;
    frames = shot->frames;
    config_dir = shot->file.parent_path();
    actors.emplace();
    for (const ActorSpec& actor : shot->actors) actors->push_back({actor.name, actor.hint});
    if (!plugin && !shot->actors.empty() && !shot->actors.front().landmark_plugin.empty())
      plugin = shot->actors.front().landmark_plugin;
    for (const auto& actor : shot->actors)
      if (plugin && actor.landmark_plugin == *plugin) {
        config = actor.landmarks_config;
        break;
      }
  } else {
    if (a.flag("init"))
      throw Error(ErrorKind::kUsage, "--init needs a SHOT: a plate has no camera or rig to fit")
          .file(input.string());
    source.path = input;
  }
  if (!plugin)
    throw Error(ErrorKind::kUsage, "landmarks needs --plugin NAME (see 'facelab_batch plugins')");
  if (const auto text = a.value("config")) {
    config = json::parse_text(*text, "--config");
    config_dir = fs::current_path();
  }
  Plates plates(source);
  if (const auto range = a.frame_range("frames")) frames = range;
  if (!frames) frames = std::array<int, 2>{plates.first_frame(), plates.last_frame()};
  if ((*frames)[0] < plates.first_frame() || (*frames)[1] > plates.last_frame())
    throw Error(ErrorKind::kUsage, "frames " + std::to_string((*frames)[0]) + "-" + std::to_string((*frames)[1]) +
                                       " are outside the plate's " + std::to_string(plates.first_frame()) + "-" +
                                       std::to_string(plates.last_frame()))
        .file(source.path.string());

  const PluginHost host;
  LandmarkDetector detector(host, *plugin, config, config_dir);
  LandmarkFile result;
  result.producer = {detector.info().name, detector.info().version, detector.model_id()};
  result.image_size = {plates.width(), plates.height()};
  result.layout = detector.info().layout;
  result.point_count = detector.info().point_count;
  result.dimensions = detector.info().dimensions;
  // Before the frames: a rig without a correspondence for this plugin fails now, not after the whole plate.
  std::optional<LandmarkInitStage> init;
  if (a.flag("init"))
    init.emplace(*shot, detector.info(), detector.model_id(),
                 embedding ? std::optional<fs::path>(*embedding) : std::nullopt);

  const int count = (*frames)[1] - (*frames)[0] + 1;
  int with_face = 0;
  const auto start = std::chrono::steady_clock::now();
  FaceFinder finder(detector, actors ? *actors : std::vector<TrackedActor>{});
  for (int frame = (*frames)[0]; frame <= (*frames)[1]; ++frame) {
    const std::vector<std::uint8_t> rgb = plates.frame_srgb8(frame);
    const RgbImageView image{plates.width(), plates.height(), static_cast<std::size_t>(plates.width()) * 3, rgb.data()};
    detector.set_frame(frame);
    std::vector<FaceLandmarks> faces = finder.find(frame, image);
    if (faces.empty()) log::warning("frame ", frame, ": no face");
    with_face += faces.empty() ? 0 : 1;
    result.frames.push_back({frame, std::move(faces)});
    const int done = frame - (*frames)[0] + 1;
    if (progress > 0 && (done % progress == 0 || done == count)) {
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      log::info("landmarks: ", done, "/", count, " frames, faces in ", with_face, ", ", static_cast<int>(ms / done),
                " ms/frame; whole-frame searches ", finder.full_searches(), ", region searches ",
                finder.region_searches());
    }
  }
  const TrackAssignment tracks = actors ? assign_tracks(result, *actors) : assign_tracks_left_to_right(result);

  if (!a.flag("no-overlays")) {
    // Labelled only now that the tracks are known: a second pass over the plate (movies decode in order).
    Plates again(source);
    for (const LandmarkFrame& frame : result.frames) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame.%04d.png", frame.frame);
      write_overlay(fs::path(*out) / "overlays" / name, again.frame_srgb8(frame.frame), again.width(), again.height(),
                    frame.faces, result.dimensions);
    }
  }
  const fs::path file = fs::path(*out) / "landmarks.json";
  write_landmarks_file(file, result);
  std::cout << "faces found in " << with_face << " of " << count << " frames (" << detector.info().name << ", "
            << result.layout << ")\n";
  for (const ActorTrack& actor : tracks.actors) {
    std::cout << "  " << actor.name << ": a face in " << actor.frames.size() << " of " << count << " frames";
    if (!actor.missing_frames.empty()) std::cout << ", none in " << frame_list(actor.missing_frames);
    std::cout << " (track";
    for (std::size_t i = 0; i < actor.tracks.size(); ++i) std::cout << (i ? ", " : " ") << actor.tracks[i];
    std::cout << ")\n";
  }
  if (tracks.unassigned_faces > 0) std::cout << "  " << tracks.unassigned_faces << " faces belong to no actor\n";
  std::cout << "wrote " << file.string() << "\n";
  if (init) {
    const fs::path solution = fs::path(*out) / "init.json";
    const InitSummary summary = init->run(result, solution, progress);
    std::cout << "landmark init: " << summary.ok << " frames ok, " << summary.no_face << " no face, "
              << summary.failed << " failed; mean landmark error " << std::setprecision(3) << summary.mean_error_px
              << " px\n"
              << "wrote " << solution.string() << "\n";
  }
  return kExitOk;
}

}  // namespace facelab::cli
