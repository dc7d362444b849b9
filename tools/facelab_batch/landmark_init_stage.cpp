#include "landmark_init_stage.h"

#include <chrono>
#include <iomanip>
#include <iostream>

#include "facelab/error.h"
#include "facelab/landmark_embedding.h"
#include "facelab/landmark_init.h"
#include "facelab/log.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/solution.h"
#include "facelab/tracks.h"

namespace facelab::cli {
namespace fs = std::filesystem;

struct LandmarkInitStage::Actor {
  const ActorSpec* spec = nullptr;
  Rig rig;
  LandmarkCorrespondence correspondence;
  std::optional<std::vector<double>> known_identity;  // from the solution ActorSpec::identity names
};

namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

// `path` as a solution file in `folder` names it (DESIGN.md §8: paths relative to the file).
std::string relative_to(const fs::path& path, const fs::path& folder) {
  return fs::absolute(path).lexically_normal().lexically_relative(fs::absolute(folder).lexically_normal()).string();
}

// The identity of a known actor: the same-named actor of the solution its spec names.
std::vector<double> known_identity(const ActorSpec& spec) {
  const fs::path file(spec.identity);
  const Solution solution = read_solution(file);
  const SolvedActor* solved = solution.find_actor(spec.name);
  if (!solved)
    throw Error(ErrorKind::kValidation, "actor '" + spec.name + "' has its identity from this solution, which "
                                        "has no actor of that name").file(file.string()).key("actors");
  return solved->identity;
}

}  // namespace

LandmarkCorrespondence choose_correspondence(const Rig& rig, const LandmarkDetectorInfo& detector,
                                             const std::string& model_id,
                                             const std::optional<fs::path>& embedding_file) {
  const auto from_file = [&](const fs::path& file) {
    const LandmarkEmbedding embedding = read_landmark_embedding(file, rig);
    if (embedding.layout != detector.layout)
      throw Error(ErrorKind::kValidation, "the embedding is for layout " + embedding.layout + ", plugin " +
                                              detector.name + " gives " + detector.layout)
          .file(file.string()).key("layout");
    log::info("landmark init: ", rig.name, " ", detector.layout, " points from ", file.string());
    return LandmarkCorrespondence::from_embedding(embedding);
  };
  if (embedding_file) return from_file(*embedding_file);
  const fs::path cached = landmark_embedding_cache_path(rig, detector.name, model_id);
  if (fs::exists(cached)) return from_file(cached);
  const std::string calibrate =
      "facelab_batch rig calibrate-landmarks " + rig.source.string() + " --plugin " + detector.name;
  if (detector.layout == "ibug68" && rig.landmarks.count("ibug68")) {
    log::warning("landmark init: no calibrated ", detector.name, " embedding for ", rig.name,
                 "; using rig.json's ibug68 vertices with the jaw on its contour. A calibrated embedding fits "
                 "the detector better: ", calibrate);
    return LandmarkCorrespondence::from_vertex_set(rig, "ibug68", "jaw");
  }
  throw Error(ErrorKind::kValidation, "no landmark embedding of this rig for plugin " + detector.name + " (" +
                                          detector.layout + " layout, looked in " + cached.string() +
                                          "); calibrate one with: " + calibrate)
      .file(rig.source.string());
}

std::vector<LandmarkObservation> observations_of(const LandmarkFile& landmarks, const std::string& actor) {
  std::vector<LandmarkObservation> observations;
  for (const LandmarkFrame& frame : landmarks.frames) {
    LandmarkObservation observation;
    observation.frame = frame.frame;
    if (const FaceLandmarks* face = actor_face(frame, actor)) {
      for (int i = 0; i < landmarks.point_count; ++i) {
        observation.points.push_back(static_cast<float>(face->points[i * landmarks.dimensions]));
        observation.points.push_back(static_cast<float>(face->points[i * landmarks.dimensions + 1]));
      }
      observation.confidence.assign(face->confidence.begin(), face->confidence.end());
    }
    observations.push_back(std::move(observation));
  }
  return observations;
}

namespace {

SolvedFrame solved_frame(const LandmarkFrameInit& init) {
  SolvedFrame frame;
  frame.frame = init.frame;
  frame.status = init.status;
  if (init.status == FrameStatus::kOk) {
    frame.pose = init.pose;
    frame.weights = init.weights;
    frame.landmark_error_px = init.reprojection_error_px;
  } else {
    frame.reason = init.reason;
  }
  return frame;
}

}  // namespace

LandmarkInitStage::LandmarkInitStage(const Shot& shot, const LandmarkDetectorInfo& detector,
                                     const std::string& model_id, const std::optional<fs::path>& embedding)
    : shot_(shot) {
  for (const ActorSpec& spec : shot.actors) {
    auto actor = std::make_unique<Actor>();
    actor->spec = &spec;
    if (spec.identity != "unknown" && spec.identity != "rig") actor->known_identity = known_identity(spec);
    // The identity modes the init uses are those the solution stores, and its rig_hash covers exactly the
    // modes loaded: load as many as render_review will (the identity's length).
    Rig all = load_rig(spec.rig);
    if (actor->known_identity && static_cast<int>(actor->known_identity->size()) > all.identity_count())
      throw Error(ErrorKind::kValidation, "actor '" + spec.name + "' has " +
                                              std::to_string(actor->known_identity->size()) +
                                              " identity weights, its rig " + std::to_string(all.identity_count()) +
                                              " modes")
          .file(spec.identity).key("actors.identity");
    const int modes = all.solve_identity_modes(actor->known_identity ? actor->known_identity->size() : 0);
    RigLoadOptions load;
    load.identity_modes = modes;
    actor->rig = modes == all.identity_count() ? std::move(all) : load_rig(spec.rig, load);
    actor->correspondence = choose_correspondence(actor->rig, detector, model_id, embedding);
    actors_.push_back(std::move(actor));
  }
}

LandmarkInitStage::~LandmarkInitStage() = default;

InitSummary LandmarkInitStage::run(const LandmarkFile& landmarks, const fs::path& solution_file, int progress) {
  const fs::path folder = solution_file.parent_path();
  Solution solution;
  solution.shot = relative_to(shot_.file, folder);
  solution.camera = shot_.camera;
  InitSummary summary;
  double error_sum = 0;
  for (const auto& actor : actors_) {
    const std::string& name = actor->spec->name;
    const std::vector<LandmarkObservation> observations = observations_of(landmarks, name);
    LandmarkInitOptions options;
    options.solve_identity = actor->spec->identity == "unknown";
    options.identity_modes = actor->rig.identity_count();
    LandmarkInitializer init(actor->rig, shot_.camera, actor->correspondence, options);
    if (!options.solve_identity) init.set_identity(actor->known_identity.value_or(std::vector<double>{}));

    SolvedActor solved;
    solved.name = name;
    solved.rig = relative_to(actor->rig.source, folder);
    solved.rig_hash = actor->rig.content_hash;
    solved.expressions = actor->rig.expression_names;

    // The first call comes when the keyframes are solved, then one per further frame.
    auto since = std::chrono::steady_clock::now();
    int keyframes = -1;
    const LandmarkInitResult result = init.run(observations, [&](int done, int total) {
      if (keyframes < 0) {
        keyframes = done;
        if (done == 0) {
          log::warning("landmark init: ", name, ": no face on any frame");
        } else {
          log::info("landmark init: ", name, ": ", done, " keyframes solved (",
                    options.solve_identity ? "identity solved" : "identity given", ") in ",
                    static_cast<int>(elapsed_ms(since)), " ms");
        }
        since = std::chrono::steady_clock::now();
      } else if (progress > 0 && (done % progress == 0 || done == total)) {
        log::info("landmark init: ", name, ": ", done, "/", total, " frames, ",
                  static_cast<int>(elapsed_ms(since) / (done - keyframes)), " ms/frame");
      }
    });
    for (const LandmarkFrameInit& frame : result.frames) solved.frames.push_back(solved_frame(frame));
    solved.identity = result.identity;

    int ok = 0, no_face = 0, failed = 0;
    double actor_error = 0;
    for (const SolvedFrame& frame : solved.frames) {
      ok += frame.status == FrameStatus::kOk;
      no_face += frame.status == FrameStatus::kNoFace;
      failed += frame.status == FrameStatus::kFailed;
      if (frame.landmark_error_px) actor_error += *frame.landmark_error_px;
    }
    std::cout << "  " << name << ": init ok on " << ok << " of " << solved.frames.size() << " frames, no face on "
              << no_face << ", failed on " << failed << "; mean landmark error "
              << std::setprecision(3) << (ok ? actor_error / ok : 0.0) << " px (RMS per frame)\n";
    summary.ok += ok;
    summary.no_face += no_face;
    summary.failed += failed;
    error_sum += actor_error;
    solution.actors.push_back(std::move(solved));
  }
  summary.mean_error_px = summary.ok ? error_sum / summary.ok : 0;
  write_solution(solution_file, solution);
  return summary;
}

}  // namespace facelab::cli
