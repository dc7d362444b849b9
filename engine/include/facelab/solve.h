// The staged photometric solve of one actor (DESIGN.md §2, §6): from the landmark init, keyframes through the
// policy's stages (light → +pose → +weights → +albedo, +identity), then every frame tracked from its neighbour,
// then overlapping windows refined jointly with the temporal term; Levenberg–Marquardt on the dense blocks with
// box constraints, alternating with an albedo update (closed form or Adam), coarse to fine over a pyramid.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/json.h"
#include "facelab/key_light.h"
#include "facelab/landmark_init.h"
#include "facelab/plates.h"
#include "facelab/plugin_host.h"
#include "facelab/rig.h"
#include "facelab/shading.h"
#include "facelab/solution.h"

namespace facelab {

// Which parameter blocks a stage frees (DESIGN.md §6); the others stay frozen.
struct StageBlocks {
  // specular: the actor's scale of the specular lobe, with a gradient only, as the albedo: a Gauss-Newton update
  // after each accepted step (its residuals are linear in it), within [0, 10].
  bool pose = false, weights = false, light = false, albedo = false, identity = false, specular = false;
  static StageBlocks parse(const json::Value& names, const std::string& file, const std::string& key);
  std::string text() const;  // "light+pose+weights"
};

struct SolveStage {
  std::string name;
  StageBlocks blocks;
  int iterations = 5;              // LM iterations per pyramid level
  std::vector<int> levels{2, 1, 0};  // pyramid levels, coarse to fine
};

// The shot's `solve` section (docs/formats.md "Solve policy"), every key optional.
struct SolvePolicy {
  int keyframes = 4;                // keyframes chosen for pose and expression diversity
  int max_samples = 6000;           // photometric samples per frame and level (a grid over the face)
  // At pyramid levels ≥ 1 the samples read the plate as the face sees it (linearize.h face_level_window), not
  // the plain box pyramid, whose pixels at the face's silhouette blend in the background and pull the face away
  // from the camera. It rasterises the face's window at full size on every draw, so it is done where that
  // window holds at most this many pixels (0: never). Measured (docs/design.md §6): on the synthetic known actor
  // the mean vertex error 0.75 → 0.67 mm, at no measurable cost at 640×480 (0.30–0.36 s per tracked frame); a
  // 1080p face would go from 0.34 to 0.53 s per frame, so the default leaves it out there.
  int face_levels_max_pixels = 250000;
  std::vector<SolveStage> stages;   // keyframe stages, in order
  SolveStage tracking;              // every frame from its neighbour
  bool per_frame_light = true;      // tracking frees a light per frame (else the keyframes' shared light)
  // The light block holds a key light beside the SH light (facelab/key_light.h): a directional light whose cast
  // shadows the samples see through Embree, frozen per linearisation. Its radiance starts at 0 and its direction
  // at the SH light's brightest side when a stage first frees the light.
  bool key_light = false;
  int window = 5;                   // frames per refinement window (0: none); windows overlap by half
  int window_iterations = 2;
  std::string albedo_update = "closed_form";  // or "adam" (docs/formats.md: measured, the closed form converges faster)
  double albedo_smoothness = 0.05;  // pull of each vertex's albedo toward its neighbours' mean per update
  double albedo_symmetry = 0.02;    // and toward its mirror vertex's (left/right)
  double adam_rate = 0.02;
  bool check_gradients = false;     // compare every device term's gradient with finite differences per stage
  // Terms by plugin name with their config (weight, robust, plugin keys); the keyframe and tracking stages use
  // every term but `temporal`, the windows all of them.
  json::Value terms;
  int checkpoint_every = 10;        // tracking: a checkpoint every N frames

  static SolvePolicy defaults();
  // Defaults overridden by `solve`; errors name the file and key ("solve.stages[1].blocks").
  static SolvePolicy parse(const json::Value& solve, const std::string& file);
};

// One frame of an actor as the solve holds it.
struct ActorFrame {
  int frame = 0;
  FrameStatus status = FrameStatus::kNoFace;
  std::string reason;
  Pose pose;
  std::vector<double> weights;     // expression weights (not the coupled parameters)
  ShLight light{};                 // per-frame light (the shared one until tracking frees it)
  KeyLight key;                    // per-frame key light, as the light
  double cost = 0;                 // photometric + other terms at the end, per 1000 residuals of photometric
  double photometric_rms = 0;      // RMS of the photometric residuals (linear RGB) at the end
  double landmark_error_px = 0;    // RMS over the used landmarks
  bool tracked = false;            // solved by the keyframe stages or tracking (a checkpoint keeps it)
};

struct ActorState {
  std::vector<ActorFrame> frames;  // the shot's frames to solve, in order
  std::vector<double> identity;    // the rig's solver modes
  std::vector<float> albedo;       // 3 per rig vertex
  ShLight light{};                 // the shared (keyframe) light
  KeyLight key;                    // the shared key light (radiance 0 until a stage frees the light with a key)
  double specular = 1.0;           // the actor's specular scale (docs/design.md §5): the shot's, then solved
                                   // by the stages that free "specular"
  std::vector<int> keyframes;      // indices into frames
  std::string stage;               // the last stage completed ("init", "keyframes:all", "tracking", "windows")
};

// A stage's cost at one pyramid level: at its first linearisation and after its last accepted step, summed over
// the frames (tracking) or windows the stage ran. Costs compare within a level, not across levels: a coarse level
// compares the model with a box-filtered plate, so its cost is not the finer level's.
struct LevelCost {
  int level = 0;
  double before = 0, after = 0;
  int iterations = 0;
};

struct StageReport {
  std::string name;
  int iterations = 0;
  std::vector<LevelCost> levels;  // in the order run, one per pyramid level
  double seconds = 0;
  std::vector<std::string> gradient_checks;  // "photometric pose rotation 2.1e-04", when asked
  // Adds `other`'s iterations and costs, level by level (tracking and the windows sum their frames' reports).
  void add(const StageReport& other);
  // "level 1: 0.31 -> 0.12, level 0: 0.25 -> 0.2" (cost per 1000 residuals of the photometric term).
  std::string level_costs() const;
};

// What the solve reads besides the state: the plates and, for the landmark term, each frame's landmarks.
struct ActorInputs {
  const Rig* rig = nullptr;
  Intrinsics camera;
  std::function<const Image&(int frame)> plate;   // linear RGB, camera.width × camera.height
  // For the landmarks term: the init's correspondence and each frame's observation (same order as the state's
  // frames); empty: the term has nothing to compare and contributes no residual.
  const LandmarkInitializer* landmarks = nullptr;
  std::vector<LandmarkObservation> observations;
  // Per frame, the camera-space depth of other actors (camera width × height, +inf where none): their pixels
  // never give this actor a sample. Empty: no other actor.
  std::function<std::vector<float>(int frame)> occluders;
  bool solve_identity = true;      // an unknown actor
  bool solve_albedo = true;        // false: a known actor's albedo (from the solution its identity came from)
};

class ActorSolver {
 public:
  // Loads the policy's terms from `plugins` (Error(kPlugin) for a missing one, kKernel for a device term that
  // does not compile) and puts the rig on the device.
  ActorSolver(compute::Context& context, const PluginHost& plugins, const SolvePolicy& policy, ActorInputs inputs);
  ~ActorSolver();

  // Chooses the keyframes of `state` (those ok frames most different in pose and expression) when it has none.
  void choose_keyframes(ActorState& state) const;
  // The keyframe stages on state.keyframes; then every other ok frame tracked from its neighbour (progress:
  // frames done, frames); then the windows. `checkpoint` is called after each stage and every
  // checkpoint_every tracked frames with the state so far. A frame whose solve throws keeps its init and is
  // marked failed with the reason; the shot goes on.
  std::vector<StageReport> run(ActorState& state, const std::function<void(int, int)>& progress = {},
                               const std::function<void(const ActorState&)>& checkpoint = {});

  // The pieces, for tests and benchmarks.
  StageReport solve_keyframes(ActorState& state, const SolveStage& stage);
  StageReport track(ActorState& state, int index);
  StageReport refine_window(ActorState& state, int first, int count);
  // Photometric RMS (linear RGB) of one frame at its state, over `level`'s samples.
  double photometric_rms(const ActorState& state, int index, int level = 0);

  // Where the solve's time goes, summed over the calls so far (ms), the parts disjoint: render — rig evaluation,
  // normals, rasterisation and sample draw of each linearisation; linearize — its device kernels (profiling
  // events); reduction — their host side (sample uploads, read back, the combine in double); combine — the frames'
  // equations mapped into the problem's, the albedo gather and the host terms; step — the damped solves; cost —
  // the cost evaluations, their rig evaluations included.
  struct Timings {
    double render_ms = 0, normal_derivatives_ms = 0, linearize_ms = 0, reduction_ms = 0, combine_ms = 0, step_ms = 0,
           cost_ms = 0;
    int linearizations = 0, cost_evaluations = 0;
  };
  const Timings& timings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace facelab
