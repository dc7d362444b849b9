#include "accuracy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Dense>

#include "facelab/error.h"
#include "facelab/rig_eval.h"

namespace facelab::bench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mm_per_unit(const Rig& rig) {
  if (rig.units == "mm") return 1.0;
  if (rig.units == "cm") return 10.0;
  if (rig.units == "m") return 1000.0;
  throw Error(ErrorKind::kValidation, "rig units '" + rig.units + "': the scorer knows mm, cm and m")
      .file(rig.source.string())
      .key("units");
}

std::vector<int> face_vertices(const Rig& rig) {
  std::vector<int> ids;
  const auto it = rig.regions.find("face");
  if (it == rig.regions.end()) {
    for (int v = 0; v < rig.vertex_count; ++v) ids.push_back(v);
  } else if (!it->second.vertex_list.empty()) {
    ids = it->second.vertex_list;
  } else {
    for (int v = it->second.first_vertex; v <= it->second.last_vertex; ++v) ids.push_back(v);
  }
  return ids;
}

// The solution's weights in the rig's expression order: matched by name, absent names are 0.
std::vector<float> rig_weights(const Rig& rig, const SolvedActor& actor, const SolvedFrame& frame) {
  std::vector<float> w(rig.expression_count(), 0.0f);
  for (std::size_t i = 0; i < actor.expressions.size(); ++i) {
    const int k = rig.expression_index(actor.expressions[i]);
    if (k < 0)
      throw Error(ErrorKind::kValidation, "expression '" + actor.expressions[i] + "' is not in the rig")
          .key("actors[" + actor.name + "].expressions");
    w[k] = static_cast<float>(frame.weights[i]);
  }
  return w;
}

struct Evaluated {
  std::vector<Vec3> camera_mm;              // face vertices
  std::vector<std::array<double, 2>> pixels;
  std::vector<std::array<double, 2>> landmark_pixels;
  std::vector<double> weights;              // rig order
};

Evaluated evaluate(const Rig& rig, const SolvedActor& actor, const SolvedFrame& frame, const Intrinsics& camera,
                   const std::vector<int>& face, const std::vector<int>& landmarks, double to_mm) {
  if (static_cast<int>(actor.identity.size()) > rig.identity_count())
    throw Error(ErrorKind::kValidation, "has " + std::to_string(actor.identity.size()) +
                                            " identity weights, the rig " + std::to_string(rig.identity_count()))
        .key("actors[" + actor.name + "].identity");
  RigCoefficients c;
  c.expressions = rig_weights(rig, actor, frame);
  c.identity.assign(actor.identity.begin(), actor.identity.end());
  Evaluated e;
  e.weights.assign(c.expressions.begin(), c.expressions.end());
  const RigEvaluation face_eval = evaluate_rig_twin(rig, rig.identity_count(), c, *frame.pose, camera, face);
  for (std::size_t i = 0; i < face.size(); ++i) {
    e.camera_mm.push_back({face_eval.camera_positions[i * 3] * to_mm, face_eval.camera_positions[i * 3 + 1] * to_mm,
                           face_eval.camera_positions[i * 3 + 2] * to_mm});
    e.pixels.push_back({face_eval.pixels[i * 2], face_eval.pixels[i * 2 + 1]});
  }
  if (!landmarks.empty()) {
    const RigEvaluation lm = evaluate_rig_twin(rig, rig.identity_count(), c, *frame.pose, camera, landmarks);
    for (std::size_t i = 0; i < landmarks.size(); ++i) e.landmark_pixels.push_back({lm.pixels[i * 2], lm.pixels[i * 2 + 1]});
  }
  return e;
}

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

double distance(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// Umeyama: the similarity s·R·x + t that best maps `from` onto `to` (least squares), applied to `from`.
std::vector<Vec3> align_similarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  const Eigen::Index n = static_cast<Eigen::Index>(from.size());
  Eigen::Matrix3Xd a(3, n), b(3, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      a(c, i) = from[i][c];
      b(c, i) = to[i][c];
    }
  const Eigen::Matrix4d m = Eigen::umeyama(a, b, true);
  std::vector<Vec3> out(from.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d y = m.topLeftCorner<3, 3>() * a.col(i) + m.topRightCorner<3, 1>();
    out[i] = {y[0], y[1], y[2]};
  }
  return out;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(p * v.size())) - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double second_difference_mm(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const std::vector<Vec3>& c) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec3 d{a[i][0] - 2 * b[i][0] + c[i][0], a[i][1] - 2 * b[i][1] + c[i][1], a[i][2] - 2 * b[i][2] + c[i][2]};
    s += std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  }
  return s / static_cast<double>(a.size());
}

ActorScore score_actor(const Rig& rig, const SolvedActor& truth, const SolvedActor& solved, const Intrinsics& camera) {
  const double to_mm = mm_per_unit(rig);
  const std::vector<int> face = face_vertices(rig);
  const auto lm = rig.landmarks.find("ibug68");
  const std::vector<int> landmarks = lm == rig.landmarks.end() ? std::vector<int>{} : lm->second;

  ActorScore s;
  s.actor = truth.name;
  s.vertex_error_mm.assign(face.size(), 0.0);
  s.aligned_error_mm.assign(face.size(), 0.0);
  std::vector<double> vertex_errors, aligned_errors;
  // Consecutive scored frames, for jitter: frame number → (truth, solution) face vertices.
  std::map<int, std::pair<std::vector<Vec3>, std::vector<Vec3>>> scored;

  for (const SolvedFrame& t : truth.frames) {
    if (t.status != FrameStatus::kOk) continue;
    ++s.truth_frames;
    const SolvedFrame* f = solved.find_frame(t.frame);
    if (!f || f->status != FrameStatus::kOk) continue;
    const Evaluated et = evaluate(rig, truth, t, camera, face, landmarks, to_mm);
    const Evaluated es = evaluate(rig, solved, *f, camera, face, landmarks, to_mm);
    FrameScore fs;
    fs.frame = t.frame;
    std::vector<double> d3(face.size()), d2(face.size());
    for (std::size_t i = 0; i < face.size(); ++i) {
      d3[i] = distance(es.camera_mm[i], et.camera_mm[i]);
      d2[i] = distance(es.pixels[i], et.pixels[i]);
      s.vertex_error_mm[i] += d3[i];
    }
    fs.vertex_mm = mean(d3);
    fs.reprojection_px = mean(d2);
    const std::vector<Vec3> aligned = align_similarity(es.camera_mm, et.camera_mm);
    std::vector<double> da(face.size());
    for (std::size_t i = 0; i < face.size(); ++i) {
      da[i] = distance(aligned[i], et.camera_mm[i]);
      s.aligned_error_mm[i] += da[i];
    }
    fs.aligned_mm = mean(da);
    std::vector<double> dl;
    for (std::size_t i = 0; i < es.landmark_pixels.size(); ++i) dl.push_back(distance(es.landmark_pixels[i], et.landmark_pixels[i]));
    fs.landmark_px = mean(dl);
    fs.rotation_deg = rotation_difference_deg(*f->pose, *t.pose);
    fs.translation_mm = distance(f->pose->translation, t.pose->translation) * to_mm;
    // The MAE runs over the truth's expressions, in the rig order both were mapped to.
    double mae = 0;
    for (const std::string& name : truth.expressions) {
      const int k = rig.expression_index(name);
      mae += std::abs(es.weights[k] - et.weights[k]);
    }
    fs.weight_mae = truth.expressions.empty() ? kNaN : mae / static_cast<double>(truth.expressions.size());
    for (int k = 0; k < rig.expression_count(); ++k) {
      fs.active += es.weights[k] > kActiveWeight;
      fs.active_truth += et.weights[k] > kActiveWeight;
    }
    vertex_errors.insert(vertex_errors.end(), d3.begin(), d3.end());
    aligned_errors.insert(aligned_errors.end(), da.begin(), da.end());
    scored[t.frame] = {et.camera_mm, es.camera_mm};
    s.frames.push_back(fs);
  }

  s.scored_frames = static_cast<int>(s.frames.size());
  s.coverage = s.truth_frames == 0 ? kNaN : double(s.scored_frames) / double(s.truth_frames);
  for (auto* errors : {&s.vertex_error_mm, &s.aligned_error_mm})
    for (double& e : *errors) e = s.scored_frames == 0 ? kNaN : e / s.scored_frames;
  auto frame_mean = [&](double FrameScore::*field) {
    std::vector<double> v;
    for (const FrameScore& f : s.frames) v.push_back(f.*field);
    return mean(v);
  };
  s.vertex_mm = mean(vertex_errors);
  s.vertex_p95_mm = percentile(vertex_errors, 0.95);
  s.aligned_mm = mean(aligned_errors);
  s.aligned_p95_mm = percentile(aligned_errors, 0.95);
  s.reprojection_px = frame_mean(&FrameScore::reprojection_px);
  s.landmark_px = frame_mean(&FrameScore::landmark_px);
  s.rotation_deg = frame_mean(&FrameScore::rotation_deg);
  s.translation_mm = frame_mean(&FrameScore::translation_mm);
  s.weight_mae = frame_mean(&FrameScore::weight_mae);
  std::vector<double> active, active_truth;
  for (const FrameScore& f : s.frames) {
    active.push_back(f.active);
    active_truth.push_back(f.active_truth);
  }
  s.active = mean(active);
  s.active_truth = mean(active_truth);

  std::vector<double> jitter, jitter_truth;
  for (const auto& [frame, meshes] : scored) {
    const auto prev = scored.find(frame - 1), next = scored.find(frame + 1);
    if (prev == scored.end() || next == scored.end()) continue;
    jitter_truth.push_back(second_difference_mm(prev->second.first, meshes.first, next->second.first));
    jitter.push_back(second_difference_mm(prev->second.second, meshes.second, next->second.second));
  }
  s.jitter_mm = mean(jitter);
  s.jitter_truth_mm = mean(jitter_truth);
  return s;
}

json::Value number(double x) { return std::isfinite(x) ? json::Value(x) : json::Value(nullptr); }

}  // namespace

Score score_solution(const Rig& rig, const Solution& truth, const Solution& solved, const std::string& label) {
  Score score;
  score.label = label;
  for (const SolvedActor& t : truth.actors) {
    const SolvedActor* s = solved.find_actor(t.name);
    if (!s)
      throw Error(ErrorKind::kValidation, "the solution has no actor '" + t.name + "' of the truth").key("actors");
    score.actors.push_back(score_actor(rig, t, *s, truth.camera));
  }
  return score;
}

Solution neutral_at_true_pose(const Solution& truth) {
  Solution s = truth;
  for (SolvedActor& a : s.actors) {
    a.identity.clear();
    for (SolvedFrame& f : a.frames) std::fill(f.weights.begin(), f.weights.end(), 0.0);
  }
  return s;
}

Solution mean_identity(const Solution& truth) {
  Solution s = truth;
  for (SolvedActor& a : s.actors) a.identity.clear();
  return s;
}

Solution truncated_identity(const Solution& truth, int modes) {
  Solution s = truth;
  for (SolvedActor& a : s.actors)
    if (static_cast<int>(a.identity.size()) > modes) a.identity.resize(static_cast<std::size_t>(modes));
  return s;
}

json::Value to_json(const Score& score, bool with_frames) {
  json::Value out = {{"label", score.label},
                     {"seconds_per_frame", score.seconds_per_frame ? json::Value(*score.seconds_per_frame) : json::Value(nullptr)}};
  out["actors"] = json::Value::array();
  for (const ActorScore& a : score.actors) {
    json::Value j = {{"actor", a.actor},
                     {"truth_frames", a.truth_frames},
                     {"scored_frames", a.scored_frames},
                     {"coverage", number(a.coverage)},
                     {"vertex_mm", number(a.vertex_mm)},
                     {"vertex_p95_mm", number(a.vertex_p95_mm)},
                     {"aligned_mm", number(a.aligned_mm)},
                     {"aligned_p95_mm", number(a.aligned_p95_mm)},
                     {"reprojection_px", number(a.reprojection_px)},
                     {"landmark_px", number(a.landmark_px)},
                     {"rotation_deg", number(a.rotation_deg)},
                     {"translation_mm", number(a.translation_mm)},
                     {"weight_mae", number(a.weight_mae)},
                     {"active", number(a.active)},
                     {"active_truth", number(a.active_truth)},
                     {"jitter_mm", number(a.jitter_mm)},
                     {"jitter_truth_mm", number(a.jitter_truth_mm)}};
    if (with_frames) {
      json::Value frames = json::Value::array();
      for (const FrameScore& f : a.frames)
        frames.push_back({{"frame", f.frame}, {"vertex_mm", number(f.vertex_mm)}, {"aligned_mm", number(f.aligned_mm)},
                          {"reprojection_px", number(f.reprojection_px)}, {"landmark_px", number(f.landmark_px)},
                          {"rotation_deg", number(f.rotation_deg)}, {"translation_mm", number(f.translation_mm)},
                          {"weight_mae", number(f.weight_mae)}, {"active", f.active}, {"active_truth", f.active_truth}});
      j["frames"] = frames;
    }
    out["actors"].push_back(j);
  }
  return out;
}

}  // namespace facelab::bench
