// Landmark initialisation (DESIGN.md §2): head pose, expression weights and, for an unknown actor, a shared
// identity from one actor's 2D landmarks, by PnP on rigid landmarks and then Ceres on the visible ones.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/solution.h"

namespace facelab {

struct Rig;
struct LandmarkEmbedding;

// Where one landmark of a layout lies on the rig: a surface point, Σ barycentrics[i] · X(vertices[i]) (a
// vertex is the case (v, v, v) with (1, 0, 0)), or a slot of a contour: the candidate vertices
// rig.contours[contour][slot] ∪ rig.contours[contour + "_forward"][slot]. A slot rests at the landmark
// vertex contours[contour][slot][0], or at the surface point of its triangle when it has one (a calibrated
// embedding's), and marches onto the outline the pose gives (landmark_embedding.h: contour_outline_vertex,
// contour_marches). project() follows the embedding's rule; a solve takes the rest or the outline, whichever
// is nearer the observed point, because the rule flips between them at a frontal view.
struct LandmarkAnchor {
  std::array<int, 3> vertices{0, 0, 0};
  std::array<double, 3> barycentrics{1, 0, 0};
  int triangle = -1;          // the rig triangle of the surface point; -1 for a vertex or a bare contour slot
  std::string contour;        // non-empty: a contour slot, `vertices` unused
  int slot = 0;
  // A calibrated surface point's refits for turned heads (LandmarkEmbedding::by_yaw): increasing yaws, the
  // point blended between them by the pose's view_yaw_deg; a triangle −1 there stands for this anchor's own.
  // Empty: the anchor holds at every yaw.
  struct Turned {
    double yaw_deg = 0;
    int triangle = -1;
    std::array<double, 3> barycentrics{1, 0, 0};
  };
  std::vector<Turned> by_yaw;

  static LandmarkAnchor vertex(int id) {
    LandmarkAnchor anchor;
    anchor.vertices = {id, id, id};
    return anchor;
  }
};

// The rig side of a landmark layout: one anchor per point, and the points that move rigidly with the head
// (the PnP first guess uses those).
struct LandmarkCorrespondence {
  std::string layout;  // "ibug68", ...
  std::vector<LandmarkAnchor> anchors;
  std::vector<int> rigid;

  // Every point at the vertex rig.landmarks[set] names; for "ibug68" the rigid subset is upstream's
  // [0, 36, 39, 42, 45, 16, 28, 31, 35], and with `jaw_contour` ("jaw") its jaw points 0–16 are slots of
  // that contour instead, for detectors that put them on the silhouette (dlib). Error(kValidation) naming
  // the rig when the set or the contour is absent.
  static LandmarkCorrespondence from_vertex_set(const Rig& rig, const std::string& set,
                                                const std::string& jaw_contour = {});
  // The points of a calibrated embedding (landmark_embedding.h), with the same rigid subset for ibug68.
  static LandmarkCorrespondence from_embedding(const LandmarkEmbedding& embedding);
};

// One actor's landmarks on one frame, in continuous pixel coordinates (DESIGN.md §4). No points (or none
// with confidence) means no face on that frame.
struct LandmarkObservation {
  int frame = 0;
  std::vector<float> points;      // point_count × 2 (u, v); a point with confidence 0 is ignored
  std::vector<float> confidence;  // point_count, in [0, 1]
};

struct LandmarkInitOptions {
  bool solve_identity = true;      // an unknown actor; false keeps the given identity (set_identity)
  int identity_modes = -1;         // -1: the rig's solver_modes
  double min_confidence = 0.3;     // points below it are not used
  double huber_px = 2.0;           // robust loss on the reprojection residual, in px
  double sparsity = 2.0;           // λ of the (smoothed) L1 term on the weights, px² per unit weight
  double sparsity_smoothing = 0.02;  // ε of the smooth L1 √(w² + ε²) − ε
  double mouth_close_penalty = 100.0;  // px per unit of mouthClose above jawOpen
  // The detectors' typical error against the rig's points, in px: the identity prior ½‖α‖²/σ_id² is
  // weighed against the landmarks as in a MAP estimate with N(0, σ²) per coordinate (weight σ² in px²).
  // Too small, and the identity absorbs the detector's systematic error as a change of the face's size
  // (which trades exactly against its distance).
  double landmark_sigma_px = 3.0;
  int max_keyframes = 4;           // keyframes solved jointly for the identity (evenly spread)
  int visibility_rounds = 3;       // keyframe solves, visibility re-evaluated before each
  int keyframe_iterations = 100;
  int frame_iterations = 10;       // the per-frame init from the previous frame
};

// What the init found on one frame.
struct LandmarkFrameInit {
  int frame = 0;
  FrameStatus status = FrameStatus::kNoFace;
  Pose pose;
  std::vector<double> weights;     // one per rig expression
  double reprojection_error_px = 0;  // RMS over the points used
  int landmarks_used = 0;          // confident and visible points
  std::vector<int> used;           // their indices, increasing
  std::string reason;              // why, when the status is kFailed
};

struct LandmarkInitResult {
  std::vector<double> identity;    // identity_modes weights (zeros when not solved and not given)
  std::vector<int> keyframes;      // indices into the observations
  std::vector<LandmarkFrameInit> frames;  // one per observation, in order
};

// Solves one actor. Holds the landmark basis (neutral, identity and expression deltas at the anchors) and a
// visibility BVH of the rig, so build it once per (rig, camera, layout) and reuse it over frames.
class LandmarkInitializer {
 public:
  // Error(kUsage) when an anchor names a vertex, triangle or contour the rig does not have, or the options
  // ask for more identity modes than it has.
  LandmarkInitializer(const Rig& rig, const Intrinsics& camera, LandmarkCorrespondence correspondence,
                      LandmarkInitOptions options = {});
  ~LandmarkInitializer();
  LandmarkInitializer(LandmarkInitializer&&) noexcept;
  LandmarkInitializer& operator=(LandmarkInitializer&&) noexcept;

  // The whole init: keyframes jointly (identity too when solve_identity), then every other frame from its
  // neighbour's result with the identity fixed. A frame without landmarks gets kNoFace and the rest go on.
  // `progress` (optional) gets (frames done, frames): once the keyframes are solved, then after each frame.
  // Error(kUsage) when an observation's point count is not the layout's.
  LandmarkInitResult run(const std::vector<LandmarkObservation>& frames,
                         const std::function<void(int, int)>& progress = {});

  // The pieces, for tests and benchmarks.

  // The first guess: pose of the neutral by PnP from the confident rigid points (all confident points
  // when fewer than 6 rigid ones are). kFailed status when fewer than 6 points are confident.
  LandmarkFrameInit first_guess(const LandmarkObservation& frame) const;
  // Ceres on the keyframes from their first guesses: poses, weights, and the shared identity.
  std::vector<LandmarkFrameInit> solve_keyframes(const std::vector<LandmarkObservation>& keyframes);
  // A few iterations of pose + weights from `start` (identity fixed, visibility at `start`).
  LandmarkFrameInit track(const LandmarkObservation& frame, const LandmarkFrameInit& start);

  const std::vector<double>& identity() const;
  void set_identity(std::vector<double> identity);  // a known actor; shorter means the rest are 0

  // The landmarks in pixels for a pose and weights at the current identity, contour slots where the pose
  // puts them: what the residuals compare against the observations.
  std::vector<std::array<double, 2>> project(const Pose& pose, const std::vector<double>& weights) const;
  // Which points the camera sees at a pose and weights (Embree, DESIGN.md §5), 1 per point; a contour slot
  // on the outline counts as seen.
  std::vector<std::uint8_t> visible(const Pose& pose, const std::vector<double>& weights) const;

  // Each landmark as a linear function of the weights and identity in rig space, with its contour slot and yaw
  // blend resolved at (pose, weights): X = neutral + Σ_m identity[3m..] α_m + Σ_e expressions[3e..] w_e; and
  // whether the camera sees it. What the solve's landmark term differentiates (the slots stay frozen within one
  // linearisation).
  struct PointModel {
    Vec3 neutral{0, 0, 0};
    std::vector<double> identity;     // modes × 3
    std::vector<double> expressions;  // expressions × 3
    bool visible = false;
  };
  std::vector<PointModel> point_models(const Pose& pose, const std::vector<double>& weights) const;

  // For derivative checks: the residuals a keyframe solve of `frame` evaluates at (estimate, identity),
  // with the points and contour slots chosen at `estimate`, without the robust loss, and their Jacobian
  // (row-major; columns: pose 6, then the weights, then the identity modes).
  std::vector<double> residuals(const LandmarkObservation& frame, const LandmarkFrameInit& estimate,
                                const std::vector<double>& identity, std::vector<double>* jacobian) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace facelab
