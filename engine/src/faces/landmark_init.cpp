// Landmark initialisation: PnP first guess, then Ceres on keyframes (pose, weights, shared identity) and a
// short per-frame solve from the neighbour. The reprojection residual chains an auto-differentiated
// projection (pose and rig-space point) with the linear rig basis at the landmark, so the 100-odd weight
// columns cost one 2×3 product each instead of a Jet per weight.
#include "facelab/landmark_init.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <opencv2/calib3d.hpp>

#include "facelab/error.h"
#include "facelab/landmark_embedding.h"
#include "facelab/rig.h"
#include "facelab/vertex_visibility.h"

namespace facelab {
namespace {

constexpr int kPoseSize = 6;       // axis-angle r, then t
constexpr int kMinPnpPoints = 6;

// The rig basis at one surface point: X = neutral + identity·α + expressions·w (each shape-major, ×3).
struct PointBasis {
  Vec3 neutral{0, 0, 0};
  std::vector<double> identity;     // modes × 3
  std::vector<double> expressions;  // expression count × 3
  int visibility_vertex = 0;        // the vertex whose visibility stands for the point
};

// What one landmark can stand on: a surface point; or a contour slot's candidate vertices (backward list,
// then forward) with, when calibrated, the surface anchor it keeps while it does not march.
struct LandmarkBasis {
  std::optional<PointBasis> surface;
  std::vector<double> yaws;           // a surface point's refits for turned heads (LandmarkAnchor::by_yaw)
  std::vector<PointBasis> turned;
  EmbeddedPoint contour;              // kind kContour for a contour slot, for the rule of landmark_embedding.h
  std::vector<int> contour_vertices;
  std::vector<PointBasis> contour_bases;

  bool slides() const { return !contour_vertices.empty(); }
  // Where the point rests without a pose: its surface point, else the landmark vertex.
  const PointBasis& rest() const { return surface ? *surface : contour_bases.front(); }
  // Where it rests on a face turned by `yaw_deg`: between the refits around that yaw.
  PointBasis rest_at(double yaw_deg) const {
    if (yaws.empty()) return rest();
    const YawBlend blend = yaw_blend(yaws, yaw_deg);
    const PointBasis &a = turned[blend.first], &b = turned[blend.second];
    PointBasis x = blend.t < 0.5 ? a : b;
    const auto mix = [&](double p, double q) { return (1 - blend.t) * p + blend.t * q; };
    for (int c = 0; c < 3; ++c) x.neutral[c] = mix(a.neutral[c], b.neutral[c]);
    for (std::size_t k = 0; k < x.identity.size(); ++k) x.identity[k] = mix(a.identity[k], b.identity[k]);
    for (std::size_t k = 0; k < x.expressions.size(); ++k) x.expressions[k] = mix(a.expressions[k], b.expressions[k]);
    return x;
  }
};

// The points a solve uses and the basis each stands on.
using Used = std::vector<std::pair<int, PointBasis>>;

// Where a landmark can stand at one pose: a surface point at `rest`; a contour slot at `rest` or on the
// outline (contour_outline_vertex), between which the embedding's rule chooses by `marches`. The outline is
// in sight by construction (a ray test at a grazing vertex says little).
struct Placement {
  PointBasis rest;
  const PointBasis* outline = nullptr;  // contour slots only
  bool marches = false;
  bool rest_seen = false;

  const PointBasis& by_rule() const { return marches ? *outline : rest; }
  bool seen_by_rule() const { return marches || rest_seen; }
};

// X_cam = Exp(r)·R₀·X + t, then the pinhole (and radial distortion) of camera.h, for Jets and doubles.
template <typename T>
void project_rig_point(const T* pose, const T* x_rig, const Intrinsics& k, T* uv) {
  const T axes[3] = {x_rig[0], -x_rig[1], -x_rig[2]};
  T x_cam[3];
  ceres::AngleAxisRotatePoint(pose, axes, x_cam);
  for (int c = 0; c < 3; ++c) x_cam[c] += pose[3 + c];
  T xn = x_cam[0] / x_cam[2], yn = x_cam[1] / x_cam[2];
  if (k.distortion) {
    const T r2 = xn * xn + yn * yn;
    const T scale = 1.0 + k.distortion->k1 * r2 + k.distortion->k2 * r2 * r2;
    xn *= scale;
    yn *= scale;
  }
  uv[0] = k.fx * xn + k.cx;
  uv[1] = k.fy * yn + k.cy;
}

// Projection of one landmark minus its observation, in px. Blocks: pose (6), weights (E) and, when the
// identity is solved, identity (K); a fixed identity is folded into the neutral.
class ReprojectionCost : public ceres::CostFunction {
 public:
  ReprojectionCost(const PointBasis& basis, const Intrinsics& camera, double u, double v,
                   const std::vector<double>* fixed_identity)
      : basis_(basis), camera_(camera), observed_{u, v}, neutral_(basis.neutral) {
    const int expressions = static_cast<int>(basis.expressions.size() / 3);
    const int modes = static_cast<int>(basis.identity.size() / 3);
    set_num_residuals(2);
    mutable_parameter_block_sizes()->push_back(kPoseSize);
    mutable_parameter_block_sizes()->push_back(expressions);
    if (fixed_identity) {
      for (int m = 0; m < std::min<int>(modes, static_cast<int>(fixed_identity->size())); ++m)
        for (int c = 0; c < 3; ++c) neutral_[c] += basis.identity[m * 3 + c] * (*fixed_identity)[m];
    } else {
      mutable_parameter_block_sizes()->push_back(modes);
    }
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::vector<int>& sizes = parameter_block_sizes();
    double x_rig[3] = {neutral_[0], neutral_[1], neutral_[2]};
    for (std::size_t block = 1; block < sizes.size(); ++block) {
      const std::vector<double>& shapes = block == 1 ? basis_.expressions : basis_.identity;
      for (int s = 0; s < sizes[block]; ++s)
        for (int c = 0; c < 3; ++c) x_rig[c] += shapes[s * 3 + c] * parameters[block][s];
    }
    using Jet = ceres::Jet<double, kPoseSize + 3>;
    Jet pose[kPoseSize], x[3], uv[2];
    for (int i = 0; i < kPoseSize; ++i) pose[i] = Jet(parameters[0][i], i);
    for (int c = 0; c < 3; ++c) x[c] = Jet(x_rig[c], kPoseSize + c);
    project_rig_point(pose, x, camera_, uv);
    for (int r = 0; r < 2; ++r) residuals[r] = uv[r].a - observed_[r];
    if (!jacobians) return std::isfinite(residuals[0]) && std::isfinite(residuals[1]);
    if (jacobians[0])
      for (int r = 0; r < 2; ++r)
        for (int i = 0; i < kPoseSize; ++i) jacobians[0][r * kPoseSize + i] = uv[r].v[i];
    for (std::size_t block = 1; block < sizes.size(); ++block) {
      if (!jacobians[block]) continue;
      const std::vector<double>& shapes = block == 1 ? basis_.expressions : basis_.identity;
      for (int r = 0; r < 2; ++r)
        for (int s = 0; s < sizes[block]; ++s) {
          double d = 0;
          for (int c = 0; c < 3; ++c) d += uv[r].v[kPoseSize + c] * shapes[s * 3 + c];
          jacobians[block][r * sizes[block] + s] = d;
        }
    }
    return true;
  }

 private:
  const PointBasis basis_;
  const Intrinsics& camera_;
  double observed_[2];
  Vec3 neutral_;
};

// Sparsity and plausibility of the weights: a smooth L1, ½r² = λ(√(w² + ε²) − ε), written as
// r = √(2λ)·w / √(√(w² + ε²) + ε) so that it stays differentiable at w = 0 (√(λw) would not); and the
// soft constraint mouthClose ≤ jawOpen (mouthClose alone pushes the lower lip through the upper).
class WeightPriorCost : public ceres::CostFunction {
 public:
  WeightPriorCost(int expressions, double lambda, double epsilon, int mouth_close, int jaw_open, double penalty)
      : scale_(std::sqrt(2 * lambda)), epsilon_(epsilon), mouth_close_(mouth_close), jaw_open_(jaw_open),
        penalty_(penalty) {
    set_num_residuals(expressions + 1);
    mutable_parameter_block_sizes()->push_back(expressions);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = parameter_block_sizes()[0];
    const double* w = parameters[0];
    double* jac = jacobians ? jacobians[0] : nullptr;
    if (jac) std::fill(jac, jac + (n + 1) * n, 0.0);
    for (int j = 0; j < n; ++j) {
      const double root = std::sqrt(w[j] * w[j] + epsilon_ * epsilon_);
      const double q = std::sqrt(root + epsilon_);
      residuals[j] = scale_ * w[j] / q;
      // d(w/q)/dw = (q − w·q')/q², q' = (w/root) / (2q)
      if (jac) jac[j * n + j] = scale_ * (q - w[j] * (w[j] / root) / (2 * q)) / (q * q);
    }
    residuals[n] = 0;
    if (mouth_close_ >= 0 && jaw_open_ >= 0) {
      const double excess = w[mouth_close_] - w[jaw_open_];
      if (excess > 0) {
        residuals[n] = penalty_ * excess;
        if (jac) {
          jac[n * n + mouth_close_] = penalty_;
          jac[n * n + jaw_open_] = -penalty_;
        }
      }
    }
    return true;
  }

 private:
  double scale_, epsilon_;
  int mouth_close_, jaw_open_;
  double penalty_;
};

// ½‖α‖²/σ² scaled by the prior's weight.
class IdentityPriorCost : public ceres::CostFunction {
 public:
  IdentityPriorCost(int modes, double weight, double stddev) : scale_(std::sqrt(weight) / stddev) {
    set_num_residuals(modes);
    mutable_parameter_block_sizes()->push_back(modes);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = parameter_block_sizes()[0];
    for (int m = 0; m < n; ++m) residuals[m] = scale_ * parameters[0][m];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + n * n, 0.0);
      for (int m = 0; m < n; ++m) jacobians[0][m * n + m] = scale_;
    }
    return true;
  }

 private:
  double scale_;
};

std::vector<int> ibug68_rigid_points() { return {0, 36, 39, 42, 45, 16, 28, 31, 35}; }

}  // namespace

LandmarkCorrespondence LandmarkCorrespondence::from_embedding(const LandmarkEmbedding& embedding) {
  LandmarkCorrespondence correspondence;
  correspondence.layout = embedding.layout;
  for (std::size_t i = 0; i < embedding.points.size(); ++i) {
    const EmbeddedPoint& point = embedding.points[i];
    LandmarkAnchor anchor;
    if (point.kind == EmbeddedPoint::Kind::kSurface)
      for (const YawPoints& turned : embedding.by_yaw) {
        const EmbeddedPoint& p = turned.points[i];
        anchor.by_yaw.push_back({turned.yaw_deg, p.triangle,
                                 {1.0 - p.barycentrics[0] - p.barycentrics[1], p.barycentrics[0], p.barycentrics[1]}});
      }
    if (point.kind == EmbeddedPoint::Kind::kContour) {
      anchor.contour = point.contour;
      anchor.slot = point.index;
    }
    if (point.triangle >= 0) {
      anchor.triangle = point.triangle;
      anchor.barycentrics = {1.0 - point.barycentrics[0] - point.barycentrics[1], point.barycentrics[0],
                             point.barycentrics[1]};
    }
    correspondence.anchors.push_back(anchor);
  }
  if (embedding.layout == "ibug68" && embedding.points.size() == 68) correspondence.rigid = ibug68_rigid_points();
  return correspondence;
}

LandmarkCorrespondence LandmarkCorrespondence::from_vertex_set(const Rig& rig, const std::string& set,
                                                               const std::string& jaw_contour) {
  const auto found = rig.landmarks.find(set);
  if (found == rig.landmarks.end())
    throw Error(ErrorKind::kValidation, "the rig has no landmark set '" + set + "'")
        .file(rig.source.string()).key("landmarks." + set);
  LandmarkCorrespondence correspondence;
  correspondence.layout = set;
  for (int id : found->second) correspondence.anchors.push_back(LandmarkAnchor::vertex(id));
  const bool ibug68 = set == "ibug68" && found->second.size() == 68;
  if (ibug68) correspondence.rigid = ibug68_rigid_points();
  if (!jaw_contour.empty()) {
    const auto contour = rig.contours.find(jaw_contour);
    if (!ibug68 || contour == rig.contours.end() || contour->second.size() != 17)
      throw Error(ErrorKind::kValidation, "jaw contour '" + jaw_contour + "' needs the ibug68 set and 17 contour "
                                          "lists in the rig")
          .file(rig.source.string()).key("contours." + jaw_contour);
    for (int k = 0; k < 17; ++k) {
      correspondence.anchors[k].contour = jaw_contour;
      correspondence.anchors[k].slot = k;
    }
  }
  return correspondence;
}

struct LandmarkInitializer::State {
  const Rig* rig = nullptr;
  Intrinsics camera;
  LandmarkCorrespondence correspondence;
  LandmarkInitOptions options;
  int expressions = 0, modes = 0;
  int mouth_close = -1, jaw_open = -1;
  std::vector<LandmarkBasis> points;  // one per layout point
  std::vector<double> identity;
  std::unique_ptr<VertexVisibility> visibility;
  mutable std::vector<float> base;  // neutral + identity deltas · base_identity, for visibility
  mutable std::vector<double> base_identity;

  PointBasis basis_at(const std::array<int, 3>& vertices, const std::array<double, 3>& barycentrics) const {
    PointBasis basis;
    basis.identity.assign(modes * 3, 0.0);
    basis.expressions.assign(expressions * 3, 0.0);
    const std::size_t stride = static_cast<std::size_t>(rig->vertex_count) * 3;
    for (int i = 0; i < 3; ++i) {
      const double b = barycentrics[i];
      if (b == 0) continue;
      const std::size_t v = static_cast<std::size_t>(vertices[i]) * 3;
      for (int c = 0; c < 3; ++c) {
        basis.neutral[c] += b * rig->neutral[v + c];
        for (int m = 0; m < modes; ++m) basis.identity[m * 3 + c] += b * rig->identity_deltas[m * stride + v + c];
        for (int e = 0; e < expressions; ++e)
          basis.expressions[e * 3 + c] += b * rig->expression_deltas[e * stride + v + c];
      }
    }
    basis.visibility_vertex = vertices[std::max_element(barycentrics.begin(), barycentrics.end()) -
                                       barycentrics.begin()];
    return basis;
  }

  Vec3 rig_point(const PointBasis& basis, const std::vector<double>& weights) const {
    Vec3 x = basis.neutral;
    for (int c = 0; c < 3; ++c) {
      for (int m = 0; m < std::min<int>(modes, static_cast<int>(identity.size())); ++m)
        x[c] += basis.identity[m * 3 + c] * identity[m];
      for (int e = 0; e < std::min<int>(expressions, static_cast<int>(weights.size())); ++e)
        x[c] += basis.expressions[e * 3 + c] * weights[e];
    }
    return x;
  }

  std::array<double, 2> pixel(const PointBasis& basis, const Pose& pose, const std::vector<double>& weights) const {
    const Vec3 x = rig_point(basis, weights);
    const double p[kPoseSize] = {pose.rotation[0], pose.rotation[1], pose.rotation[2],
                                 pose.translation[0], pose.translation[1], pose.translation[2]};
    std::array<double, 2> uv;
    project_rig_point(p, x.data(), camera, uv.data());
    return uv;
  }

  // The deformed rig (rig space) at the current identity and `weights`. The identity is folded into a cached
  // base mesh and only non-zero weights are added (the L1 term keeps most at their bound 0), which makes
  // this a few ms rather than a full rig evaluation.
  std::vector<float> deformed(const std::vector<double>& weights) const {
    if (base_identity != identity || base.empty()) {
      base.assign(rig->neutral.begin(), rig->neutral.end());
      const std::size_t stride = base.size();
      for (int m = 0; m < modes; ++m) {
        const float a = static_cast<float>(identity[m]);
        if (a == 0) continue;
        const float* delta = rig->identity_deltas.data() + m * stride;
        for (std::size_t i = 0; i < stride; ++i) base[i] += a * delta[i];
      }
      base_identity = identity;
    }
    std::vector<float> positions = base;
    const std::size_t stride = positions.size();
    for (int e = 0; e < std::min<int>(expressions, static_cast<int>(weights.size())); ++e) {
      const float w = static_cast<float>(weights[e]);
      if (w == 0) continue;
      const float* delta = rig->expression_deltas.data() + e * stride;
      for (std::size_t i = 0; i < stride; ++i) positions[i] += w * delta[i];
    }
    return positions;
  }

  // Which of `vertices` the camera sees with the deformed rig `positions` at `pose` (Embree).
  std::vector<std::uint8_t> vertices_visible(const std::vector<float>& positions, const Pose& pose,
                                             const std::vector<int>& vertices) const {
    std::vector<float> camera_positions(positions.size());
    const Mat3 r = pose.matrix();
    for (std::size_t v = 0; v < positions.size(); v += 3) {
      const float x = positions[v], y = positions[v + 1], z = positions[v + 2];
      for (int c = 0; c < 3; ++c)
        camera_positions[v + c] =
            static_cast<float>(r[c][0] * x + r[c][1] * y + r[c][2] * z + pose.translation[c]);
    }
    visibility->update(camera_positions);
    return visibility->visible(vertices);
  }

  // Where each point can stand at `pose` and `weights`, and whether the camera sees its rest there.
  std::vector<Placement> placed(const Pose& pose, const std::vector<double>& weights) const {
    const std::vector<float> positions = deformed(weights);
    std::vector<Placement> placements;
    std::vector<int> vertices;
    const double yaw = view_yaw_deg(pose);
    for (const LandmarkBasis& point : points) {
      Placement placement;
      placement.rest = point.rest_at(yaw);
      if (point.slides()) {
        const int vertex = contour_outline_vertex(*rig, point.contour, positions, pose);
        const auto at = std::find(point.contour_vertices.begin(), point.contour_vertices.end(), vertex);
        placement.outline = &point.contour_bases[at - point.contour_vertices.begin()];
        placement.marches = contour_marches(*rig, point.contour, pose);
      }
      vertices.push_back(placement.rest.visibility_vertex);
      placements.push_back(std::move(placement));
    }
    const std::vector<std::uint8_t> seen = vertices_visible(positions, pose, vertices);
    for (std::size_t i = 0; i < placements.size(); ++i) placements[i].rest_seen = seen[i];
    return placements;
  }

  bool confident(const LandmarkObservation& frame, int point) const {
    return frame.confidence[point] >= options.min_confidence && std::isfinite(frame.points[2 * point]) &&
           std::isfinite(frame.points[2 * point + 1]);
  }

  // The points a solve from `estimate` uses: confident and in sight there; a contour slot (unless `contours`
  // is off) at its rest or on the outline, whichever is nearer the observation. The embedding's rule flips
  // between the two as a side of the face turns edge-on to the camera (at a frontal view), where they lie
  // several px apart while the detector's point moves smoothly: near the flip the observation tells which.
  Used usable(const LandmarkObservation& frame, const LandmarkFrameInit& estimate, bool contours = true) const {
    std::vector<Placement> placements = placed(estimate.pose, estimate.weights);
    Used used;
    for (std::size_t point = 0; point < points.size(); ++point) {
      Placement& placement = placements[point];
      if (!confident(frame, static_cast<int>(point))) continue;
      if (!points[point].slides()) {
        if (placement.rest_seen) used.emplace_back(static_cast<int>(point), std::move(placement.rest));
        continue;
      }
      if (!contours) continue;
      const PointBasis* best = placement.outline;
      if (placement.rest_seen) {
        const auto distance = [&](const PointBasis& basis) {
          const auto uv = pixel(basis, estimate.pose, estimate.weights);
          return std::hypot(uv[0] - frame.points[2 * point], uv[1] - frame.points[2 * point + 1]);
        };
        if (distance(placement.rest) < distance(*placement.outline)) best = &placement.rest;
      }
      used.emplace_back(static_cast<int>(point), *best);
    }
    return used;
  }

  // Adds one frame's residuals; `robust` off leaves out the loss (the derivative check compares raw terms).
  void add_frame(ceres::Problem& problem, const LandmarkObservation& frame,
                 const Used& used, double* pose, double* weights,
                 double* solved_identity, bool robust) const {
    for (const auto& [point, basis] : used) {
      auto* cost = new ReprojectionCost(basis, camera, frame.points[2 * point], frame.points[2 * point + 1],
                                        solved_identity ? nullptr : &identity);
      ceres::LossFunction* loss =
          robust ? new ceres::ScaledLoss(new ceres::HuberLoss(options.huber_px), frame.confidence[point],
                                         ceres::TAKE_OWNERSHIP)
                 : nullptr;
      if (solved_identity)
        problem.AddResidualBlock(cost, loss, pose, weights, solved_identity);
      else
        problem.AddResidualBlock(cost, loss, pose, weights);
    }
    problem.AddResidualBlock(new WeightPriorCost(expressions, options.sparsity, options.sparsity_smoothing,
                                                 mouth_close, jaw_open, options.mouth_close_penalty),
                             nullptr, weights);
    for (int e = 0; e < expressions; ++e) {
      problem.SetParameterLowerBound(weights, e, 0.0);
      problem.SetParameterUpperBound(weights, e, 1.0);
    }
  }

  void finish(LandmarkFrameInit& result, const LandmarkObservation& frame,
              const Used& used) const {
    double sum = 0;
    result.used.clear();
    for (const auto& [point, basis] : used) {
      const auto uv = pixel(basis, result.pose, result.weights);
      sum += std::pow(uv[0] - frame.points[2 * point], 2) + std::pow(uv[1] - frame.points[2 * point + 1], 2);
      result.used.push_back(point);
    }
    result.landmarks_used = static_cast<int>(used.size());
    result.reprojection_error_px = used.empty() ? 0 : std::sqrt(sum / used.size());
    result.status = FrameStatus::kOk;
    result.reason.clear();
  }

  // `joint`: several keyframes coupled only through the identity, whose normal equations are mostly zero:
  // sparse Cholesky was 2.3x faster than dense on four ICT keyframes (bench_landmark_init).
  ceres::Solver::Options solver_options(int iterations, bool joint) const {
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    if (joint && ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE))
      solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver.max_num_iterations = iterations;
    solver.logging_type = ceres::SILENT;
    solver.num_threads = 1;
    return solver;
  }

  void check_observation(const LandmarkObservation& frame) const {
    const std::size_t n = points.size();
    if (frame.points.empty() && frame.confidence.empty()) return;
    if (frame.points.size() != 2 * n || frame.confidence.size() != n)
      throw Error(ErrorKind::kUsage, "landmarks of layout '" + correspondence.layout + "' need " +
                                         std::to_string(n) + " points with a confidence each, got " +
                                         std::to_string(frame.points.size() / 2) + " points and " +
                                         std::to_string(frame.confidence.size()) + " confidences")
          .frame(frame.frame);
  }

  bool has_face(const LandmarkObservation& frame) const {
    if (frame.points.empty()) return false;
    for (std::size_t point = 0; point < points.size(); ++point)
      if (confident(frame, static_cast<int>(point))) return true;
    return false;
  }
};

namespace {

void pose_to_array(const Pose& pose, double* p) {
  for (int c = 0; c < 3; ++c) p[c] = pose.rotation[c], p[3 + c] = pose.translation[c];
}
Pose pose_from_array(const double* p) {
  Pose pose;
  for (int c = 0; c < 3; ++c) pose.rotation[c] = p[c], pose.translation[c] = p[3 + c];
  return pose;
}

}  // namespace

LandmarkInitializer::LandmarkInitializer(const Rig& rig, const Intrinsics& camera,
                                         LandmarkCorrespondence correspondence, LandmarkInitOptions options)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.rig = &rig;
  s.camera = camera;
  s.correspondence = std::move(correspondence);
  s.options = options;
  s.expressions = rig.expression_count();
  s.modes = options.identity_modes < 0 ? std::min(rig.identity_solver_modes, rig.identity_count())
                                       : options.identity_modes;
  if (s.modes > rig.identity_count())
    throw Error(ErrorKind::kUsage, "landmark init asks for " + std::to_string(s.modes) +
                                       " identity modes, the rig has " + std::to_string(rig.identity_count()))
        .file(rig.source.string());
  s.mouth_close = rig.expression_index("mouthClose");
  s.jaw_open = rig.expression_index("jawOpen");
  s.identity.assign(s.modes, 0.0);

  const auto check_vertex = [&](int v, const std::string& what) {
    if (v < 0 || v >= rig.vertex_count)
      throw Error(ErrorKind::kUsage, what + " names vertex " + std::to_string(v) + ", the rig has " +
                                         std::to_string(rig.vertex_count))
          .file(rig.source.string());
  };
  for (std::size_t point = 0; point < s.correspondence.anchors.size(); ++point) {
    const LandmarkAnchor& anchor = s.correspondence.anchors[point];
    const std::string what = s.correspondence.layout + " point " + std::to_string(point);
    LandmarkBasis basis;
    std::array<int, 3> vertices = anchor.vertices;
    if (anchor.triangle >= 0) {
      if (anchor.triangle >= rig.triangle_count())
        throw Error(ErrorKind::kUsage, what + " names triangle " + std::to_string(anchor.triangle) +
                                           ", the rig has " + std::to_string(rig.triangle_count()))
            .file(rig.source.string());
      for (int i = 0; i < 3; ++i) vertices[i] = rig.triangles[anchor.triangle * 3 + i];
    }
    if (!anchor.contour.empty()) {
      const auto backward = rig.contours.find(anchor.contour);
      const auto forward = rig.contours.find(anchor.contour + "_forward");
      const auto has_slot = [&](const auto& contour) {
        return contour != rig.contours.end() && anchor.slot >= 0 &&
               anchor.slot < static_cast<int>(contour->second.size()) && !contour->second[anchor.slot].empty();
      };
      if (!has_slot(backward) || !has_slot(forward))
        throw Error(ErrorKind::kUsage, what + " names slot " + std::to_string(anchor.slot) + " of contours '" +
                                           anchor.contour + "' and '" + anchor.contour +
                                           "_forward', which the rig does not have")
            .file(rig.source.string());
      basis.contour.kind = EmbeddedPoint::Kind::kContour;
      basis.contour.contour = anchor.contour;
      basis.contour.index = anchor.slot;
      basis.contour_vertices = backward->second[anchor.slot];
      basis.contour_vertices.insert(basis.contour_vertices.end(), forward->second[anchor.slot].begin(),
                                    forward->second[anchor.slot].end());
      for (int v : basis.contour_vertices) {
        check_vertex(v, what);
        basis.contour_bases.push_back(s.basis_at({v, v, v}, {1, 0, 0}));
      }
    }
    if (anchor.contour.empty() || anchor.triangle >= 0) {
      for (int v : vertices) check_vertex(v, what);
      basis.surface = s.basis_at(vertices, anchor.barycentrics);
    }
    for (const LandmarkAnchor::Turned& turned : anchor.by_yaw) {
      if (turned.triangle >= rig.triangle_count())
        throw Error(ErrorKind::kUsage, what + " at yaw " + std::to_string(turned.yaw_deg) + " names triangle " +
                                           std::to_string(turned.triangle) + ", the rig has " +
                                           std::to_string(rig.triangle_count()))
            .file(rig.source.string());
      if (!basis.yaws.empty() && !(turned.yaw_deg > basis.yaws.back()))
        throw Error(ErrorKind::kUsage, what + ": the yaws of its turned-head points must increase")
            .file(rig.source.string());
      basis.yaws.push_back(turned.yaw_deg);
      if (turned.triangle < 0) {
        basis.turned.push_back(basis.rest());
        continue;
      }
      const int* t = &rig.triangles[3 * turned.triangle];
      basis.turned.push_back(s.basis_at({t[0], t[1], t[2]}, turned.barycentrics));
    }
    s.points.push_back(std::move(basis));
  }
  s.visibility = std::make_unique<VertexVisibility>(rig.triangles, rig.vertex_count, opaque_triangles(rig));
}

LandmarkInitializer::~LandmarkInitializer() = default;
LandmarkInitializer::LandmarkInitializer(LandmarkInitializer&&) noexcept = default;
LandmarkInitializer& LandmarkInitializer::operator=(LandmarkInitializer&&) noexcept = default;

const std::vector<double>& LandmarkInitializer::identity() const { return state_->identity; }

void LandmarkInitializer::set_identity(std::vector<double> identity) {
  identity.resize(state_->modes, 0.0);
  state_->identity = std::move(identity);
}

std::vector<std::array<double, 2>> LandmarkInitializer::project(const Pose& pose,
                                                                const std::vector<double>& weights) const {
  std::vector<std::array<double, 2>> pixels;
  for (const Placement& placement : state_->placed(pose, weights))
    pixels.push_back(state_->pixel(placement.by_rule(), pose, weights));
  return pixels;
}

std::vector<LandmarkInitializer::PointModel> LandmarkInitializer::point_models(const Pose& pose,
                                                                               const std::vector<double>& weights) const {
  std::vector<PointModel> out;
  for (const Placement& placement : state_->placed(pose, weights)) {
    const auto& basis = placement.by_rule();
    PointModel p;
    p.neutral = basis.neutral;
    p.identity = basis.identity;
    p.expressions = basis.expressions;
    p.visible = placement.seen_by_rule();
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<std::uint8_t> LandmarkInitializer::visible(const Pose& pose, const std::vector<double>& weights) const {
  std::vector<std::uint8_t> seen;
  for (const Placement& placement : state_->placed(pose, weights)) seen.push_back(placement.seen_by_rule());
  return seen;
}

std::vector<double> LandmarkInitializer::residuals(const LandmarkObservation& frame,
                                                  const LandmarkFrameInit& estimate,
                                                  const std::vector<double>& identity,
                                                  std::vector<double>* jacobian) const {
  const State& s = *state_;
  s.check_observation(frame);
  double pose[kPoseSize];
  pose_to_array(estimate.pose, pose);
  std::vector<double> weights = estimate.weights, alpha = identity;
  weights.resize(s.expressions, 0.0);
  alpha.resize(s.modes, 0.0);
  ceres::Problem problem;
  s.add_frame(problem, frame, s.usable(frame, estimate), pose, weights.data(), alpha.data(), false);
  problem.AddResidualBlock(new IdentityPriorCost(s.modes, s.options.landmark_sigma_px * s.options.landmark_sigma_px,
                                                      s.rig->identity_weight_stddev),
                           nullptr, alpha.data());
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = {pose, weights.data(), alpha.data()};
  evaluate.apply_loss_function = false;
  std::vector<double> values;
  ceres::CRSMatrix sparse;
  problem.Evaluate(evaluate, nullptr, &values, nullptr, jacobian ? &sparse : nullptr);
  if (jacobian) {
    jacobian->assign(static_cast<std::size_t>(sparse.num_rows) * sparse.num_cols, 0.0);
    for (int row = 0; row < sparse.num_rows; ++row)
      for (int i = sparse.rows[row]; i < sparse.rows[row + 1]; ++i)
        (*jacobian)[static_cast<std::size_t>(row) * sparse.num_cols + sparse.cols[i]] = sparse.values[i];
  }
  return values;
}

LandmarkFrameInit LandmarkInitializer::first_guess(const LandmarkObservation& frame) const {
  const State& s = *state_;
  s.check_observation(frame);
  LandmarkFrameInit result;
  result.frame = frame.frame;
  result.weights.assign(s.expressions, 0.0);
  if (!s.has_face(frame)) return result;

  std::vector<int> points;
  for (int point : s.correspondence.rigid)
    if (s.confident(frame, point)) points.push_back(point);
  if (static_cast<int>(points.size()) < kMinPnpPoints) {
    points.clear();
    for (int point = 0; point < static_cast<int>(s.points.size()); ++point)
      if (s.confident(frame, point)) points.push_back(point);
  }
  result.status = FrameStatus::kFailed;
  if (static_cast<int>(points.size()) < kMinPnpPoints) {
    result.reason = "only " + std::to_string(points.size()) + " landmarks with confidence >= " +
                    std::to_string(s.options.min_confidence) + " (PnP needs " + std::to_string(kMinPnpPoints) + ")";
    return result;
  }

  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int point : points) {
    const Vec3 x = s.rig_point(s.points[point].rest(), result.weights);
    object.emplace_back(x[0], x[1], x[2]);
    image.emplace_back(frame.points[2 * point], frame.points[2 * point + 1]);
  }
  const cv::Matx33d k(s.camera.fx, 0, s.camera.cx, 0, s.camera.fy, s.camera.cy, 0, 0, 1);
  cv::Mat distortion = cv::Mat::zeros(4, 1, CV_64F);
  if (s.camera.distortion) {
    distortion.at<double>(0) = s.camera.distortion->k1;
    distortion.at<double>(1) = s.camera.distortion->k2;
  }
  cv::Mat rvec, tvec;
  // EPnP needs no start; the iterative (LM) refinement from it fixes EPnP's bias on few noisy points.
  if (!cv::solvePnP(object, image, k, distortion, rvec, tvec, false, cv::SOLVEPNP_EPNP) ||
      !cv::solvePnP(object, image, k, distortion, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE) ||
      tvec.at<double>(2) <= 0) {
    result.reason = "PnP on " + std::to_string(points.size()) + " landmarks found no head pose in front of the camera";
    return result;
  }

  // OpenCV: X_cam = R_cv·X + t. FaceLab: R = Exp(r)·R₀, so Exp(r) = R_cv·R₀ᵀ (R₀ is its own transpose).
  cv::Matx33d r_cv;
  cv::Rodrigues(rvec, r_cv);
  const cv::Matx33d r0(1, 0, 0, 0, -1, 0, 0, 0, -1);
  cv::Vec3d r;
  cv::Rodrigues(cv::Mat(r_cv * r0), r);
  for (int c = 0; c < 3; ++c) {
    result.pose.rotation[c] = r[c];
    result.pose.translation[c] = tvec.at<double>(c);
  }
  Used used;
  for (int point : points) used.emplace_back(point, s.points[point].rest());
  s.finish(result, frame, used);
  return result;
}

std::vector<LandmarkFrameInit> LandmarkInitializer::solve_keyframes(const std::vector<LandmarkObservation>& keyframes) {
  State& s = *state_;
  std::vector<LandmarkFrameInit> results;
  for (const LandmarkObservation& frame : keyframes) results.push_back(first_guess(frame));
  std::vector<std::array<double, kPoseSize>> poses(keyframes.size());
  std::vector<std::vector<double>> weights(keyframes.size(), std::vector<double>(s.expressions, 0.0));
  std::vector<double> identity = s.identity;
  for (std::size_t k = 0; k < keyframes.size(); ++k) pose_to_array(results[k].pose, poses[k].data());

  std::vector<Used> used(keyframes.size());
  for (int round = 0; round < std::max(1, s.options.visibility_rounds); ++round) {
    ceres::Problem problem;
    bool any = false;
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      if (results[k].status != FrameStatus::kOk) continue;
      // Which contour candidate is the outline depends on the pose, and PnP's is rough: the first round fits
      // the fixed points alone, as long as there are later rounds.
      used[k] = s.usable(keyframes[k], results[k], round > 0 || s.options.visibility_rounds < 2);
      s.add_frame(problem, keyframes[k], used[k], poses[k].data(), weights[k].data(),
                  s.options.solve_identity && s.modes > 0 ? identity.data() : nullptr, true);
      any = true;
    }
    if (!any) break;
    if (s.options.solve_identity && s.modes > 0)
      problem.AddResidualBlock(new IdentityPriorCost(s.modes, s.options.landmark_sigma_px * s.options.landmark_sigma_px,
                                                      s.rig->identity_weight_stddev),
                               nullptr, identity.data());
    ceres::Solver::Summary summary;
    ceres::Solve(s.solver_options(s.options.keyframe_iterations, keyframes.size() > 1), &problem, &summary);
    if (s.options.solve_identity) s.identity = identity;
    for (std::size_t k = 0; k < keyframes.size(); ++k) {
      if (results[k].status != FrameStatus::kOk) continue;
      results[k].pose = pose_from_array(poses[k].data());
      results[k].weights = weights[k];
    }
  }
  for (std::size_t k = 0; k < keyframes.size(); ++k)
    if (results[k].status == FrameStatus::kOk) s.finish(results[k], keyframes[k], used[k]);
  return results;
}

LandmarkFrameInit LandmarkInitializer::track(const LandmarkObservation& frame, const LandmarkFrameInit& start) {
  const State& s = *state_;
  s.check_observation(frame);
  LandmarkFrameInit result = start.status == FrameStatus::kOk ? start : first_guess(frame);
  result.frame = frame.frame;
  if (!s.has_face(frame)) {
    result.status = FrameStatus::kNoFace;
    return result;
  }
  if (result.status != FrameStatus::kOk) return result;
  result.weights.resize(s.expressions, 0.0);
  const auto used = s.usable(frame, result);
  double pose[kPoseSize];
  pose_to_array(result.pose, pose);
  ceres::Problem problem;
  s.add_frame(problem, frame, used, pose, result.weights.data(), nullptr, true);
  ceres::Solver::Summary summary;
  ceres::Solve(s.solver_options(s.options.frame_iterations, false), &problem, &summary);
  result.pose = pose_from_array(pose);
  s.finish(result, frame, used);
  return result;
}

LandmarkInitResult LandmarkInitializer::run(const std::vector<LandmarkObservation>& frames,
                                            const std::function<void(int, int)>& progress) {
  const State& s = *state_;
  for (const LandmarkObservation& frame : frames) s.check_observation(frame);
  LandmarkInitResult result;
  std::vector<int> with_face;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i)
    if (s.has_face(frames[i])) with_face.push_back(i);
  const int count = std::min<int>(std::max(1, s.options.max_keyframes), static_cast<int>(with_face.size()));
  for (int k = 0; k < count; ++k) {
    const int at = count == 1 ? 0 : static_cast<int>(std::lround(k * (with_face.size() - 1.0) / (count - 1)));
    result.keyframes.push_back(with_face[at]);
  }
  std::vector<LandmarkObservation> keyframes;
  for (int i : result.keyframes) keyframes.push_back(frames[i]);
  const std::vector<LandmarkFrameInit> solved = solve_keyframes(keyframes);
  const int total = static_cast<int>(frames.size());
  int done = static_cast<int>(keyframes.size());
  if (progress) progress(done, total);

  LandmarkFrameInit previous;
  std::size_t next_key = 0;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    if (next_key < result.keyframes.size() && result.keyframes[next_key] == i) {
      result.frames.push_back(solved[next_key++]);
    } else {
      LandmarkFrameInit none;
      none.frame = frames[i].frame;
      result.frames.push_back(s.has_face(frames[i]) ? track(frames[i], previous) : none);
      if (progress) progress(++done, total);
    }
    if (result.frames.back().status == FrameStatus::kOk) previous = result.frames.back();
  }
  result.identity = s.identity;
  return result;
}

}  // namespace facelab
