// Calibration of a landmark embedding (landmark_embedding.h): synthetic views of the rig, the detector on
// each, and per landmark the surface point or contour pick that best explains the detections.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <set>

#include "facelab/colour.h"
#include "facelab/error.h"
#include "facelab/landmark_embedding.h"
#include "facelab/plugin_host.h"
#include "facelab/rig_render.h"
#include "facelab/synth.h"

namespace facelab {

namespace {

// Triangles refined by Gauss-Newton per landmark, from the candidates ranked by the cost at their centroid.
constexpr int kRefinedTriangles = 24;
constexpr int kGaussNewtonIterations = 8;
// The smallest set of detected views a fit may rest on.
constexpr int kMinimumViews = 3;

// Expressions the views draw from (ARKit names, those the rig has): the shapes that move landmarks most.
const std::vector<std::vector<std::string>> kExpressionPresets = {
    {"jawOpen"},
    {"mouthSmile_L", "mouthSmile_R"},
    {"eyeBlink_L", "eyeBlink_R"},
    {"browInnerUp_L", "browInnerUp_R"},
    {"browDown_L", "browDown_R"},
    {"eyeWide_L", "eyeWide_R"},
    {"mouthFunnel"},
    {"mouthPucker"},
    {"mouthFrown_L", "mouthFrown_R"},
    {"mouthStretch_L", "mouthStretch_R"},
    {"eyeSquint_L", "eyeSquint_R"},
    {"jawLeft"},
    {"jawRight"},
};

struct View {
  Pose pose;
  RigCoefficients coefficients;
  ShLight light;
};

// Poses as in performance.h (Exp(r) = Ry(yaw)·Rx(pitch)·Rz(roll) about the camera's axes), framed as
// synthetic shots are, with a little translation so the face is not always centred.
std::vector<View> make_views(const Rig& rig, const CalibrationViews& options, const Intrinsics& camera,
                             int identity_modes) {
  const Vec3 framing = framing_translation(rig, camera, options.face_height);
  std::vector<View> views;
  for (int i = 0; i < options.count; ++i) {
    std::seed_seq sequence{static_cast<std::uint32_t>(options.seed), static_cast<std::uint32_t>(options.seed >> 32),
                           static_cast<std::uint32_t>(i), 0x1a9d3u};
    std::mt19937_64 rng(sequence);
    auto uniform = [&](double range) { return std::uniform_real_distribution<double>(-range, range)(rng); };
    const double yaw = uniform(options.yaw_range_deg);
    const double pitch = uniform(options.pitch_range_deg);
    const double roll = uniform(options.roll_range_deg);

    View view;
    view.pose.rotation = yaw_pitch_roll(yaw, pitch, roll);
    const double depth_jitter = uniform(0.06 * framing[2]);
    view.pose.translation = {framing[0] + uniform(1.5), framing[1] + uniform(1.5), framing[2] + depth_jitter};

    view.coefficients.expressions.assign(rig.expression_count(), 0.0f);
    // A fifth of the views neutral, the rest one or two presets at random strength.
    if (std::uniform_real_distribution<double>(0, 1)(rng) >= 0.2) {
      const int presets = 1 + int(std::uniform_int_distribution<int>(0, 1)(rng));
      for (int p = 0; p < presets; ++p) {
        const auto& preset = kExpressionPresets[std::uniform_int_distribution<std::size_t>(
            0, kExpressionPresets.size() - 1)(rng)];
        const float weight = static_cast<float>(std::uniform_real_distribution<double>(0.3, 1.0)(rng));
        for (const std::string& name : preset)
          if (const int e = rig.expression_index(name); e >= 0) view.coefficients.expressions[e] = weight;
      }
    }
    std::normal_distribution<float> mode(0.0f, rig.identity_weight_stddev);
    view.coefficients.identity.resize(identity_modes);
    for (float& a : view.coefficients.identity) a = mode(rng);
    view.light = key_fill_light(options.seed * 1000003u + std::uint64_t(i));
    views.push_back(std::move(view));
  }
  return views;
}

std::vector<std::uint8_t> display_srgb8(const Image& image) {
  std::vector<std::uint8_t> rgb(image.rgb.size());
  for (std::size_t i = 0; i < rgb.size(); ++i)
    rgb[i] = static_cast<std::uint8_t>(std::lround(std::clamp(linear_to_srgb(image.rgb[i]), 0.0f, 1.0f) * 255.0f));
  return rgb;
}

// One detected landmark; weight 0 when the detector gave none.
struct Observation {
  double u = 0, v = 0, weight = 0;
};

std::vector<Observation> observations(const LandmarkPrediction& prediction, int point_count, int dimensions) {
  std::vector<Observation> out(point_count);
  for (int i = 0; i < point_count; ++i) {
    const double u = prediction.points[i * dimensions], v = prediction.points[i * dimensions + 1];
    const double confidence = prediction.confidence[i];
    if (std::isfinite(u) && std::isfinite(v) && confidence > 0) out[i] = {u, v, confidence};
  }
  return out;
}

// Renders every view and hands the detector's best face (if any) to `use` with the renderer's results.
template <typename Use>
int render_and_detect(compute::Context& context, const Rig& rig, LandmarkDetector& detector,
                      const CalibrationViews& options, const std::function<void(int, int)>& progress, Use use) {
  if (options.count < 1) throw Error(ErrorKind::kUsage, "calibration needs at least one view (--renders)");
  const Intrinsics camera = Intrinsics::from_fov_y(options.fov_y_deg, options.width, options.height);
  const int identity_modes = std::clamp(options.identity_modes, 0, rig.identity_count());
  const std::vector<View> views = make_views(rig, options, camera, identity_modes);
  RigRenderer renderer(context, rig, identity_modes, skin_albedo(rig, options.seed));
  const Image background = synthetic_background(options.width, options.height);
  const LandmarkDetectorInfo& info = detector.info();
  int detected = 0;
  for (int i = 0; i < int(views.size()); ++i) {
    // Lambertian, as the cached calibrations of earlier releases were made: the detector's bias is a property of
    // the face's shape and shading, and a specular sheen would re-calibrate every embedding at once.
    renderer.render(views[i].coefficients, views[i].pose, camera, views[i].light, 0.0f);
    Image plate = background;
    composite(renderer.shaded(), plate);
    const std::vector<std::uint8_t> rgb = display_srgb8(plate);
    const RgbImageView image{plate.width, plate.height, std::size_t(plate.width) * 3, rgb.data()};
    const std::vector<FaceBox> boxes = detector.detect(image);
    if (!boxes.empty()) {
      const LandmarkPrediction prediction = detector.predict(image, boxes.front());
      use(views[i].pose, renderer, observations(prediction, info.point_count, info.dimensions), camera);
      ++detected;
    }
    if (progress) progress(i + 1, int(views.size()));
  }
  return detected;
}

double huber(double r, double delta) { return r <= delta ? 0.5 * r * r : delta * (r - 0.5 * delta); }

// What the fit keeps of one detected view.
struct CalibrationView {
  Pose pose;
  Mat3 rotation;
  std::vector<float> rig_positions;  // every vertex, rig space
  std::vector<Observation> observed;
};

using ViewMask = std::vector<char>;

// The robust, confidence-weighted reprojection cost of one landmark's candidate positions over the views.
class ReprojectionFit {
 public:
  ReprojectionFit(const Rig& rig, const std::vector<CalibrationView>& views, const Intrinsics& camera,
                  double huber_px)
      : rig_(rig), views_(views), camera_(camera), huber_px_(huber_px) {}

  // `views`, when given, says which views count (one flag per view).
  double surface_cost(int point, int triangle, const std::array<double, 2>& b, const ViewMask* views = nullptr) const {
    double cost = 0;
    for (std::size_t i = 0; i < views_.size(); ++i) {
      const CalibrationView& view = views_[i];
      const Observation& o = view.observed[point];
      if (o.weight <= 0 || (views && !(*views)[i])) continue;
      const auto uv = project(camera_, view.pose.to_camera(surface_point(view, triangle, b)));
      cost += o.weight * huber(std::hypot(uv[0] - o.u, uv[1] - o.v), huber_px_);
    }
    return cost;
  }

  // Gauss-Newton with IRLS weights on (b1, b2), kept inside the triangle (a better point outside it is
  // another candidate triangle's business).
  std::array<double, 2> refine(int point, int triangle, std::array<double, 2> b, const ViewMask* views) const {
    const int* t = &rig_.triangles[3 * triangle];
    for (int iteration = 0; iteration < kGaussNewtonIterations; ++iteration) {
      double h[3] = {0, 0, 0}, g[2] = {0, 0};
      for (std::size_t i = 0; i < views_.size(); ++i) {
        const CalibrationView& view = views_[i];
        const Observation& o = view.observed[point];
        if (o.weight <= 0 || (views && !(*views)[i])) continue;
        const Vec3 x = view.pose.to_camera(surface_point(view, triangle, b));
        const auto uv = project(camera_, x);
        const double ru = uv[0] - o.u, rv = uv[1] - o.v, r = std::hypot(ru, rv);
        const double w = o.weight * (r <= huber_px_ ? 1.0 : huber_px_ / r);
        const auto dp = project_jacobian(camera_, x);
        double j[2][2];
        for (int e = 0; e < 2; ++e) {
          Vec3 edge;
          for (int c = 0; c < 3; ++c)
            edge[c] = view.rig_positions[3 * t[e + 1] + c] - view.rig_positions[3 * t[0] + c];
          const Vec3 d = rotate(view.rotation, edge);
          for (int row = 0; row < 2; ++row) j[row][e] = dp[row][0] * d[0] + dp[row][1] * d[1] + dp[row][2] * d[2];
        }
        h[0] += w * (j[0][0] * j[0][0] + j[1][0] * j[1][0]);
        h[1] += w * (j[0][0] * j[0][1] + j[1][0] * j[1][1]);
        h[2] += w * (j[0][1] * j[0][1] + j[1][1] * j[1][1]);
        g[0] += w * (j[0][0] * ru + j[1][0] * rv);
        g[1] += w * (j[0][1] * ru + j[1][1] * rv);
      }
      // A little damping: a sliver triangle's Hessian is near singular along its short side.
      const double damping = 1e-6 * (h[0] + h[2]) + 1e-12;
      const double a = h[0] + damping, c = h[2] + damping, det = a * c - h[1] * h[1];
      if (!(det > 0)) break;
      b[0] -= (c * g[0] - h[1] * g[1]) / det;
      b[1] -= (a * g[1] - h[1] * g[0]) / det;
      b = clamp_to_triangle(b);
    }
    return b;
  }

  double vertex_cost(int point, const std::vector<int>& vertex_per_view, const ViewMask* views = nullptr) const {
    double cost = 0;
    for (std::size_t i = 0; i < views_.size(); ++i) {
      const Observation& o = views_[i].observed[point];
      if (o.weight <= 0 || (views && !(*views)[i])) continue;
      const int v = vertex_per_view[i];
      const Vec3 x{views_[i].rig_positions[3 * v], views_[i].rig_positions[3 * v + 1],
                   views_[i].rig_positions[3 * v + 2]};
      const auto uv = project(camera_, views_[i].pose.to_camera(x));
      cost += o.weight * huber(std::hypot(uv[0] - o.u, uv[1] - o.v), huber_px_);
    }
    return cost;
  }

 private:
  Vec3 surface_point(const CalibrationView& view, int triangle, const std::array<double, 2>& b) const {
    const int* t = &rig_.triangles[3 * triangle];
    const double w[3] = {1.0 - b[0] - b[1], b[0], b[1]};
    Vec3 x{0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) x[c] += w[k] * view.rig_positions[3 * t[k] + c];
    return x;
  }

  static std::array<double, 2> clamp_to_triangle(std::array<double, 2> b) {
    b[0] = std::max(b[0], 0.0);
    b[1] = std::max(b[1], 0.0);
    const double sum = b[0] + b[1];
    if (sum > 1) b = {b[0] / sum, b[1] / sum};
    return b;
  }

  const Rig& rig_;
  const std::vector<CalibrationView>& views_;
  Intrinsics camera_;
  double huber_px_;
};

// The surface point of least cost among the candidate triangles (those ranked best at their centroid, refined).
std::pair<EmbeddedPoint, double> best_surface_point(const ReprojectionFit& fit, int point,
                                                    const std::set<int>& candidates, const ViewMask* views) {
  std::vector<std::pair<double, int>> ranked;
  for (int t : candidates) ranked.emplace_back(fit.surface_cost(point, t, {1.0 / 3, 1.0 / 3}, views), t);
  std::sort(ranked.begin(), ranked.end());
  if (ranked.size() > std::size_t(kRefinedTriangles)) ranked.resize(kRefinedTriangles);
  EmbeddedPoint best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const auto& [centroid_cost, t] : ranked) {
    const std::array<double, 2> b = fit.refine(point, t, {1.0 / 3, 1.0 / 3}, views);
    const double cost = fit.surface_cost(point, t, b, views);
    if (cost < best_cost) {
      best_cost = cost;
      best.triangle = t;
      best.barycentrics = {static_cast<float>(b[0]), static_cast<float>(b[1])};
    }
  }
  return {best, best_cost};
}

// Adds to `seen` the triangles each detected point lands on: those of the four pixel centres around it, since
// the nearest one may lie across a triangle edge (or off the face) from the point itself.
void back_project(const VisibilityBuffer& visibility, const std::vector<Observation>& observed,
                  std::vector<std::set<int>>& seen) {
  const PixelRegion& region = visibility.region;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    if (observed[i].weight <= 0) continue;
    const int x0 = int(std::floor(observed[i].u - 0.5)), y0 = int(std::floor(observed[i].v - 0.5));
    for (int y = y0; y <= y0 + 1; ++y)
      for (int x = x0; x <= x0 + 1; ++x) {
        if (x < region.x0 || x >= region.x1 || y < region.y0 || y >= region.y1) continue;
        const int t = visibility.triangle[std::size_t(y - region.y0) * region.width() + (x - region.x0)];
        if (t >= 0) seen[i].insert(t);
      }
  }
}

// Points whose detections follow the face's outline rather than a fixed place on the skin.
std::vector<int> outline_points(const std::string& layout) {
  const auto groups = landmark_groups(layout);
  const auto jaw = groups.find("jaw");
  return jaw == groups.end() ? std::vector<int>{} : jaw->second;
}

// The surface points refitted at yaws `step` apart through 0, as far as the views reach, each on the views
// within one step of it; a point with fewer than kMinimumViews detections there keeps its own. Empty when
// fewer than two such yaws have kMinimumViews views.
std::vector<YawPoints> fit_by_yaw(const ReprojectionFit& fit, const std::vector<CalibrationView>& views,
                                  const std::vector<EmbeddedPoint>& points,
                                  const std::vector<std::set<int>>& candidates, double step) {
  if (!(step > 0)) return {};
  std::vector<double> yaws;
  for (const CalibrationView& view : views) yaws.push_back(view_yaw_deg(view.pose));
  const auto [lowest, highest] = std::minmax_element(yaws.begin(), yaws.end());
  std::vector<YawPoints> by_yaw;
  for (int k = int(std::ceil(*lowest / step)); k <= int(std::floor(*highest / step)); ++k) {
    YawPoints turned;
    turned.yaw_deg = k * step;
    ViewMask near(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) near[v] = std::abs(yaws[v] - turned.yaw_deg) <= step;
    if (std::count(near.begin(), near.end(), 1) < kMinimumViews) continue;
    turned.points.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (points[i].kind != EmbeddedPoint::Kind::kSurface) continue;
      int detected = 0;
      for (std::size_t v = 0; v < views.size(); ++v) detected += near[v] && views[v].observed[i].weight > 0;
      if (detected >= kMinimumViews) turned.points[i] = best_surface_point(fit, int(i), candidates[i], &near).first;
    }
    by_yaw.push_back(std::move(turned));
  }
  if (by_yaw.size() < 2) by_yaw.clear();
  return by_yaw;
}

}  // namespace

LandmarkEmbedding calibrate_landmark_embedding(compute::Context& context, const Rig& rig,
                                               LandmarkDetector& detector, const CalibrationOptions& options) {
  const LandmarkDetectorInfo& info = detector.info();
  const int point_count = info.point_count;
  std::vector<CalibrationView> views;
  std::vector<std::set<int>> seen(point_count);  // per point, the triangles its detections land on
  std::vector<std::vector<int>> triangles_of_vertex(rig.vertex_count);
  Intrinsics camera;

  render_and_detect(context, rig, detector, options.views, options.progress,
                    [&](const Pose& pose, const RigRenderer& renderer, std::vector<Observation> observed,
                        const Intrinsics& view_camera) {
                      camera = view_camera;
                      if (views.empty())
                        for (int t : renderer.triangle_ids())
                          for (int c = 0; c < 3; ++c) triangles_of_vertex[rig.triangles[3 * t + c]].push_back(t);
                      back_project(renderer.visibility(), observed, seen);
                      views.push_back({pose, pose.matrix(), renderer.evaluation().rig_positions, std::move(observed)});
                    });
  if (int(views.size()) < kMinimumViews)
    throw Error(ErrorKind::kValidation, "the " + info.name + " detector found a face in " +
                                            std::to_string(views.size()) + " of " +
                                            std::to_string(options.views.count) +
                                            " calibration renders; at least " + std::to_string(kMinimumViews) +
                                            " are needed")
        .file(rig.source.string());

  const ReprojectionFit fit(rig, views, camera, options.huber_px);
  LandmarkEmbedding embedding;
  embedding.layout = info.layout;
  embedding.topology_hash = rig.topology_hash;
  embedding.plugin = info.name;
  embedding.model_id = detector.model_id();
  embedding.renders = int(views.size());
  embedding.points.resize(point_count);
  embedding.fit_error_px.resize(point_count);

  // Per jaw contour k: the vertex it picks in each view, and the views where it marches.
  std::vector<EmbeddedPoint> contours;
  std::vector<std::vector<int>> picks;
  std::vector<ViewMask> marching, resting;
  if (rig.contours.count("jaw") && rig.contours.count("jaw_forward"))
    for (int k = 0; k < int(rig.contours.at("jaw").size()); ++k) {
      EmbeddedPoint contour;
      contour.kind = EmbeddedPoint::Kind::kContour;
      contour.contour = "jaw";
      contour.index = k;
      std::vector<int> vertices;
      ViewMask marches, rests;
      for (const CalibrationView& view : views) {
        vertices.push_back(contour_vertex(rig, contour, view.rig_positions, view.pose));
        marches.push_back(contour_marches(rig, contour, view.pose));
        rests.push_back(!marches.back());
      }
      contours.push_back(contour);
      picks.push_back(std::move(vertices));
      marching.push_back(std::move(marches));
      resting.push_back(std::move(rests));
    }
  const std::vector<int> outline = outline_points(info.layout);

  std::vector<std::set<int>> candidates(point_count);
  for (int i = 0; i < point_count; ++i) {
    for (int t : seen[i])
      for (int c = 0; c < 3; ++c)
        for (int neighbour : triangles_of_vertex[rig.triangles[3 * t + c]]) candidates[i].insert(neighbour);
    auto [best, best_cost] = best_surface_point(fit, i, candidates[i], nullptr);

    // An outline point may instead march along a jaw contour, resting either at the contour's landmark
    // vertex or at a surface point fitted to the views where the contour does not march.
    if (std::find(outline.begin(), outline.end(), i) != outline.end())
      for (std::size_t k = 0; k < contours.size(); ++k) {
        const double cost = fit.vertex_cost(i, picks[k]);
        if (cost < best_cost) best_cost = cost, best = contours[k];
        auto [anchor, resting_cost] = best_surface_point(fit, i, candidates[i], &resting[k]);
        const double anchored_cost = resting_cost + fit.vertex_cost(i, picks[k], &marching[k]);
        if (anchor.triangle >= 0 && anchored_cost < best_cost) {
          best_cost = anchored_cost;
          best = contours[k];
          best.triangle = anchor.triangle;
          best.barycentrics = anchor.barycentrics;
        }
      }
    if (!std::isfinite(best_cost))
      throw Error(ErrorKind::kValidation, "point " + std::to_string(i) + " of " + info.layout +
                                              " never landed on the rendered rig in the calibration renders")
          .file(rig.source.string());
    embedding.points[i] = best;
  }
  embedding.by_yaw = fit_by_yaw(fit, views, embedding.points, candidates, options.yaw_step_deg);

  std::vector<double> distance_sum(point_count, 0.0);
  std::vector<int> detections(point_count, 0);
  for (const CalibrationView& view : views) {
    const std::vector<float> points = evaluate_embedding(embedding, rig, view.rig_positions, view.pose);
    for (int i = 0; i < point_count; ++i) {
      const Observation& o = view.observed[i];
      if (o.weight <= 0) continue;
      const auto uv = project(camera, view.pose.to_camera({points[3 * i], points[3 * i + 1], points[3 * i + 2]}));
      distance_sum[i] += std::hypot(uv[0] - o.u, uv[1] - o.v);
      ++detections[i];
    }
  }
  // Every point has detections: one without any has no candidate triangle and was refused above.
  for (int i = 0; i < point_count; ++i) embedding.fit_error_px[i] = static_cast<float>(distance_sum[i] / detections[i]);
  return embedding;
}

EmbeddingAccuracy measure_embedding(compute::Context& context, const Rig& rig, LandmarkDetector& detector,
                                    const LandmarkEmbedding& embedding, const CalibrationViews& views) {
  const LandmarkDetectorInfo& info = detector.info();
  if (embedding.layout != info.layout || int(embedding.points.size()) != info.point_count)
    throw Error(ErrorKind::kUsage, "the embedding is for layout " + embedding.layout + " (" +
                                       std::to_string(embedding.points.size()) + " points); the " + info.name +
                                       " detector gives " + info.layout + " (" +
                                       std::to_string(info.point_count) + " points)");
  std::vector<std::vector<double>> distances(info.point_count);  // per point, one per render that has it
  EmbeddingAccuracy accuracy;
  accuracy.renders = render_and_detect(
      context, rig, detector, views, {},
      [&](const Pose& pose, const RigRenderer& renderer, const std::vector<Observation>& observed,
          const Intrinsics& camera) {
        const std::vector<float> points = evaluate_embedding(embedding, rig, renderer.evaluation().rig_positions, pose);
        for (int i = 0; i < info.point_count; ++i) {
          if (observed[i].weight <= 0) continue;
          const auto uv = project(camera, pose.to_camera({points[3 * i], points[3 * i + 1], points[3 * i + 2]}));
          distances[i].push_back(std::hypot(uv[0] - observed[i].u, uv[1] - observed[i].v));
        }
      });
  const double none = std::numeric_limits<double>::quiet_NaN();
  accuracy.mean_distance_px.resize(info.point_count);
  for (int i = 0; i < info.point_count; ++i)
    accuracy.mean_distance_px[i] = distances[i].empty() ? none
        : std::accumulate(distances[i].begin(), distances[i].end(), 0.0) / double(distances[i].size());

  auto summarise = [&](const std::string& group, const std::vector<int>& ids) {
    std::vector<double> all;
    for (int i : ids) all.insert(all.end(), distances[i].begin(), distances[i].end());
    if (all.empty()) {
      accuracy.group_mean_px[group] = accuracy.group_median_px[group] = none;
      return;
    }
    accuracy.group_mean_px[group] = std::accumulate(all.begin(), all.end(), 0.0) / double(all.size());
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    accuracy.group_median_px[group] = all[all.size() / 2];
  };
  for (const auto& [name, ids] : landmark_groups(info.layout)) summarise(name, ids);
  std::vector<int> every(info.point_count);
  std::iota(every.begin(), every.end(), 0);
  summarise("all", every);
  return accuracy;
}

}  // namespace facelab
