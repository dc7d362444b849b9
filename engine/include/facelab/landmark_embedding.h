// Where a landmark layout's points sit on a rig (DESIGN.md §8 `facelab.landmark_embedding/1`): per point a
// surface point (triangle + barycentrics) or a pose-dependent pick along a jaw contour, learnt per rig by
// rendering it and running the detector on the renders (calibration), in place of ICP.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/rig.h"

namespace facelab {

class LandmarkDetector;

// One landmark of a layout on the rig.
struct EmbeddedPoint {
  enum class Kind { kSurface, kContour };
  Kind kind = Kind::kSurface;
  // kSurface: a rig triangle (DESIGN.md §5 ids) and the barycentrics (b1, b2) of its 2nd and 3rd vertex
  // (b0 = 1 − b1 − b2), as in the visibility buffer; the point moves with the deformed surface.
  // kContour: optional (triangle −1 when absent), where the point sits while its contour does not march
  // (contour_marches), in place of the landmark vertex contours[contour][index][0].
  int triangle = -1;
  std::array<float, 2> barycentrics{0.0f, 0.0f};
  // kContour: rig.contours[contour][index] and rig.contours[contour + "_forward"][index] are the candidates;
  // the pose picks one (contour_vertex). Only "jaw" is defined.
  std::string contour;
  int index = -1;
};

// A turned head's surface points: the embedding's kSurface points refitted on the calibration views turned
// near `yaw_deg` (view_yaw_deg). Detectors drift as the head turns (MediaPipe reads a 60° profile as a face
// turned ~50°), which one point per landmark cannot follow.
struct YawPoints {
  double yaw_deg = 0;
  // One per layout point: a surface point (triangle ≥ 0), or triangle −1 where the embedding's own point
  // holds at this yaw (contour points, and points too rarely detected at this yaw to refit).
  std::vector<EmbeddedPoint> points;
};

struct LandmarkEmbedding {
  std::string layout;         // "ibug68", "mediapipe478", ...
  std::string topology_hash;  // the rig's; triangle ids mean nothing on another topology
  // Provenance: the detector that calibrated it (empty for an embedding made from a vertex list).
  std::string plugin, model_id;
  int renders = 0;            // renders the fit used
  std::vector<EmbeddedPoint> points;  // one per layout point, in layout order
  // Increasing yaw_deg; empty: `points` hold at every yaw. Between two entries a surface point moves
  // linearly (in rig space) from one's point to the other's; beyond the ends it stays at the nearest.
  std::vector<YawPoints> by_yaw;
  // Per point: the fit's mean reprojection distance over the calibration renders (px at the calibration
  // size); empty when unknown.
  std::vector<float> fit_error_px;
};

// An embedding that puts point i on vertex `vertices[i]` (e.g. rig.json's `ibug68`): the vertex as a
// corner of one of its triangles. Error(kValidation) for a vertex no triangle uses.
LandmarkEmbedding embedding_from_vertices(const Rig& rig, const std::string& layout,
                                          const std::vector<int>& vertices);

// The vertex a contour point picks for a pose (the rule of the ICT README, "Jaw contours for landmark
// marching"): a side landmark (jaw 0–6, 10–16) whose side of the face is turned away from the camera takes
// the candidate of contours.jaw[k] ∪ jaw_forward[k] that is extreme in image x toward that side (the
// silhouette); turned toward the camera it stays on the landmark vertex jaw[k][0]. A chin landmark (7–9)
// takes the candidate lowest in the image among jaw[k] (chin raised) or jaw_forward[k] (chin lowered).
// rig_positions: every vertex, rig space (the evaluated rig). Error(kValidation) when the rig lacks the
// contour lists or the index.
int contour_vertex(const Rig& rig, const EmbeddedPoint& point, const std::vector<float>& rig_positions,
                   const Pose& pose);

// The candidate contour_vertex takes when the point marches: the silhouette pick of a side landmark, the
// lowest of a chin landmark, whether or not the pose makes it march.
int contour_outline_vertex(const Rig& rig, const EmbeddedPoint& point, const std::vector<float>& rig_positions,
                           const Pose& pose);

// How far the face is turned from the camera about its vertical, in degrees: the angle, seen from above,
// between the face's forward axis and the direction from the head to the camera; 0 facing the camera,
// positive as performance.h's yaw (the face toward the image's left).
double view_yaw_deg(const Pose& pose);

// Where a view turned by `yaw_deg` falls among increasing `yaws_deg` (those of LandmarkEmbedding::by_yaw):
// the entries around it and the blend t of the second, point = (1 − t)·first + t·second (first = second
// beyond the ends). yaws_deg must not be empty.
struct YawBlend {
  int first = 0, second = 0;
  double t = 0;
};
YawBlend yaw_blend(const std::vector<double>& yaws_deg, double yaw_deg);

// Whether a contour point follows the silhouette for this pose (chin landmarks always, side landmarks when
// their side is turned away from the camera) rather than staying at its landmark vertex or surface anchor.
bool contour_marches(const Rig& rig, const EmbeddedPoint& point, const Pose& pose);

// Rig-space positions of every embedded point, point count × 3, for an evaluated rig (rig_positions: every
// vertex, rig space) seen with `pose`. Error(kValidation) when the embedding's topology hash is not the rig's.
std::vector<float> evaluate_embedding(const LandmarkEmbedding& embedding, const Rig& rig,
                                      const std::vector<float>& rig_positions, const Pose& pose);

// facelab.landmark_embedding/1 (docs/formats.md), written atomically.
void write_landmark_embedding(const std::filesystem::path& path, const LandmarkEmbedding& embedding);
// Reads it for `rig`: another topology hash, a triangle id or contour the rig lacks, or a point count that
// disagrees with `points` are Error(kValidation) naming the file and key.
LandmarkEmbedding read_landmark_embedding(const std::filesystem::path& path, const Rig& rig);

// Where calibrate-landmarks keeps an embedding by default: cache_root()/landmarks/<key>.json with the key
// from the rig's topology hash, the plugin's name, its model id and the calibration's revision.
std::filesystem::path landmark_embedding_cache_path(const Rig& rig, const std::string& plugin,
                                                    const std::string& model_id);

// Named groups of a layout's points for reports: ibug68 and mediapipe478 have jaw (mediapipe478: the
// face oval), brows, eyes, nose, mouth, and iris (mediapipe478). Other layouts: empty.
std::map<std::string, std::vector<int>> landmark_groups(const std::string& layout);

// The synthetic views of calibration: random poses, expressions and identities of the rig rendered with
// FaceLab's image model (skin albedo, key/fill light, the synthetic background), converted to display sRGB.
struct CalibrationViews {
  int count = 24;
  std::uint64_t seed = 1;
  int width = 640, height = 480;
  double fov_y_deg = 30.0;
  double face_height = 0.35;      // as SynthOptions::face_height
  double yaw_range_deg = 40.0;    // yaw uniform in ±range
  double pitch_range_deg = 15.0;
  double roll_range_deg = 5.0;
  int identity_modes = 50;        // identity α ~ N(0, stddev) on the first modes (0: the neutral)
};

struct CalibrationOptions {
  CalibrationViews views;
  double huber_px = 2.0;  // robust loss scale of the fit
  // Spacing of the yaws at which surface points are refitted (LandmarkEmbedding::by_yaw), each on the views
  // within one spacing of it; 0 fits one point per landmark for every yaw. The yaws run in steps of it
  // through 0 and as far as the views reach.
  double yaw_step_deg = 20.0;
  // Called after each render with (renders done, renders in all).
  std::function<void(int, int)> progress;
};

// Renders `options.views`, runs `detector` on each render (its best face), and fits every point of the
// detector's layout: a surface point minimising the robust, confidence-weighted reprojection distance to
// the detections over the renders, searched over the triangles the detections back-project onto (through
// the visibility buffer) and their neighbours, barycentrics refined by Gauss-Newton; jaw-outline points
// (ibug68 0–16, the mediapipe478 face oval) become contour points where a contour fits them better; then
// the surface points are refitted per yaw (options.yaw_step_deg, LandmarkEmbedding::by_yaw).
// Renders without a detected face are skipped; fewer than 3 detected is Error(kValidation).
LandmarkEmbedding calibrate_landmark_embedding(compute::Context& context, const Rig& rig,
                                               LandmarkDetector& detector, const CalibrationOptions& options);

// How far the detections on `views` land from the projected embedded points.
struct EmbeddingAccuracy {
  int renders = 0;                          // renders with a detected face
  std::vector<double> mean_distance_px;     // per point, over those renders
  // Per landmark_groups group of the layout, and "all": the mean and the median over the group's points and
  // the renders. A median far below the mean says the detector, not the embedding, went astray on some.
  std::map<std::string, double> group_mean_px, group_median_px;
};

// Renders `views` (choose a seed other than calibration's for held-out views), detects, and compares.
EmbeddingAccuracy measure_embedding(compute::Context& context, const Rig& rig, LandmarkDetector& detector,
                                    const LandmarkEmbedding& embedding, const CalibrationViews& views);

}  // namespace facelab
