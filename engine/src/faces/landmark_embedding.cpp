#include "facelab/landmark_embedding.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/hash.h"
#include "facelab/json.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormatName = "facelab.landmark_embedding";
// Part of the cache key: raised when calibration learns something new (2: the per-yaw refits), so that a
// cached embedding from before is calibrated again rather than reused.
constexpr int kCalibrationRevision = 2;
// Barycentrics are stored as floats; a round trip through decimal may step this far outside the triangle.
constexpr double kBarycentricSlack = 1e-4;

Vec3 vertex(const std::vector<float>& positions, int v) {
  return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

const std::vector<std::vector<int>>& contour_lists(const Rig& rig, const std::string& name) {
  const auto it = rig.contours.find(name);
  if (it == rig.contours.end())
    throw Error(ErrorKind::kValidation, "the rig has no contour '" + name + "' for contour landmarks")
        .file(rig.source.string()).key("contours." + name);
  return it->second;
}

// The candidate of `candidates` furthest along the image direction of the camera-space axis `outward`.
int extreme_along(const std::vector<int>& candidates, const std::vector<float>& rig_positions, const Pose& pose,
                  const Vec3& outward) {
  const double length = std::hypot(outward[0], outward[1]);
  const double dx = length > 0 ? outward[0] / length : 0.0, dy = length > 0 ? outward[1] / length : 0.0;
  int best = candidates.front();
  double best_extent = -1e30;
  for (int v : candidates) {
    const Vec3 x = pose.to_camera(vertex(rig_positions, v));
    if (!(x[2] > 0)) continue;
    const double extent = dx * x[0] / x[2] + dy * x[1] / x[2];
    if (extent > best_extent) best_extent = extent, best = v;
  }
  return best;
}

// Well-formed but inconsistent with the rig: kValidation, naming the file and key like json::Object's errors.
Error invalid(const json::Object& object, const std::string& key, const std::string& message) {
  return Error(ErrorKind::kValidation, message).file(object.file()).key(object.key_path(key));
}

// `triangle` and `barycentrics` of a point entry, checked against the rig.
void read_surface_point(const json::Object& p, const Rig& rig, EmbeddedPoint& point) {
  point.triangle = p.get<int>("triangle");
  if (point.triangle < 0 || point.triangle >= rig.triangle_count())
    throw invalid(p, "triangle", "the rig has " + std::to_string(rig.triangle_count()) + " triangles");
  const auto b = p.get<std::vector<double>>("barycentrics");
  if (b.size() != 2 || b[0] < -kBarycentricSlack || b[1] < -kBarycentricSlack || b[0] + b[1] > 1 + kBarycentricSlack)
    throw invalid(p, "barycentrics", "expected [b1, b2] with b1, b2 >= 0 and b1 + b2 <= 1");
  point.barycentrics = {static_cast<float>(b[0]), static_cast<float>(b[1])};
}

// The contour's two candidate lists for the point, checked.
std::pair<const std::vector<int>&, const std::vector<int>&> contour_candidates(const Rig& rig,
                                                                               const EmbeddedPoint& point) {
  const auto& backward = contour_lists(rig, point.contour);
  const auto& forward = contour_lists(rig, point.contour + "_forward");
  const int k = point.index;
  if (k < 0 || k >= int(backward.size()) || k >= int(forward.size()) || backward[k].empty() || forward[k].empty())
    throw Error(ErrorKind::kValidation, "contour '" + point.contour + "' has no candidate list " + std::to_string(k))
        .file(rig.source.string()).key("contours." + point.contour);
  return {backward[k], forward[k]};
}

bool is_chin(const Rig& rig, const EmbeddedPoint& point) {
  return contour_lists(rig, point.contour).size() == 17 && point.index >= 7 && point.index <= 9;
}

// A face axis (camera space) points away from the camera when it runs along the ray to the head.
bool turned_away(const Vec3& axis, const Pose& pose) { return dot(axis, pose.translation) > 0; }

Vec3 surface_position(const Rig& rig, const EmbeddedPoint& point, const std::vector<float>& rig_positions) {
  const double b1 = point.barycentrics[0], b2 = point.barycentrics[1], b0 = 1.0 - b1 - b2;
  const int* t = &rig.triangles[3 * point.triangle];
  const Vec3 p0 = vertex(rig_positions, t[0]), p1 = vertex(rig_positions, t[1]), p2 = vertex(rig_positions, t[2]);
  Vec3 x;
  for (int c = 0; c < 3; ++c) x[c] = b0 * p0[c] + b1 * p1[c] + b2 * p2[c];
  return x;
}

}  // namespace

LandmarkEmbedding embedding_from_vertices(const Rig& rig, const std::string& layout,
                                          const std::vector<int>& vertices) {
  // The first triangle of each vertex, and its corner there.
  std::vector<int> triangle_of(rig.vertex_count, -1), corner_of(rig.vertex_count, 0);
  for (int t = rig.triangle_count() - 1; t >= 0; --t)
    for (int c = 0; c < 3; ++c) triangle_of[rig.triangles[3 * t + c]] = t, corner_of[rig.triangles[3 * t + c]] = c;

  LandmarkEmbedding embedding;
  embedding.layout = layout;
  embedding.topology_hash = rig.topology_hash;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= rig.vertex_count || triangle_of[v] < 0)
      throw Error(ErrorKind::kValidation, "vertex " + std::to_string(v) + " of " + layout +
                                              " point " + std::to_string(i) + " is on no triangle of the rig")
          .file(rig.source.string()).key("landmarks." + layout + "[" + std::to_string(i) + "]");
    EmbeddedPoint point;
    point.triangle = triangle_of[v];
    point.barycentrics = {corner_of[v] == 1 ? 1.0f : 0.0f, corner_of[v] == 2 ? 1.0f : 0.0f};
    embedding.points.push_back(point);
  }
  return embedding;
}

double view_yaw_deg(const Pose& pose) {
  // The face looks along its rig +z; facing the camera, −forward points along the head's position.
  const Vec3 forward = rotate(pose.matrix(), {0, 0, 1});
  const double turn = std::atan2(-forward[0], -forward[2]);
  const double bearing = std::atan2(pose.translation[0], pose.translation[2]);
  return (turn - bearing) * 180.0 / 3.14159265358979323846;
}

YawBlend yaw_blend(const std::vector<double>& yaws, double yaw_deg) {
  const int last = static_cast<int>(yaws.size()) - 1;
  if (yaw_deg <= yaws.front()) return {0, 0, 0};
  if (yaw_deg >= yaws.back()) return {last, last, 0};
  int j = 0;
  while (j + 1 < last && yaws[j + 1] <= yaw_deg) ++j;
  return {j, j + 1, (yaw_deg - yaws[j]) / (yaws[j + 1] - yaws[j])};
}

bool contour_marches(const Rig& rig, const EmbeddedPoint& point, const Pose& pose) {
  const auto [backward, forward] = contour_candidates(rig, point);
  if (is_chin(rig, point)) return true;
  const double side = rig.neutral[3 * backward[0]] < 0 ? -1.0 : 1.0;
  return turned_away(rotate(pose.matrix(), {side, 0, 0}), pose);
}

int contour_vertex(const Rig& rig, const EmbeddedPoint& point, const std::vector<float>& rig_positions,
                   const Pose& pose) {
  if (!contour_marches(rig, point, pose)) return contour_candidates(rig, point).first[0];
  return contour_outline_vertex(rig, point, rig_positions, pose);
}

int contour_outline_vertex(const Rig& rig, const EmbeddedPoint& point, const std::vector<float>& rig_positions,
                           const Pose& pose) {
  const auto [backward, forward] = contour_candidates(rig, point);
  const Mat3 r = pose.matrix();
  if (is_chin(rig, point)) {
    const Vec3 up = rotate(r, {0, 1, 0});
    return extreme_along(turned_away(up, pose) ? backward : forward, rig_positions, pose, {-up[0], -up[1], -up[2]});
  }
  const double side = rig.neutral[3 * backward[0]] < 0 ? -1.0 : 1.0;
  std::vector<int> candidates = forward;
  candidates.insert(candidates.end(), backward.begin(), backward.end());
  return extreme_along(candidates, rig_positions, pose, rotate(r, {side, 0, 0}));
}

std::vector<float> evaluate_embedding(const LandmarkEmbedding& embedding, const Rig& rig,
                                      const std::vector<float>& rig_positions, const Pose& pose) {
  if (embedding.topology_hash != rig.topology_hash)
    throw Error(ErrorKind::kValidation, "the landmark embedding is for topology " + embedding.topology_hash +
                                            ", the rig has " + rig.topology_hash)
        .file(rig.source.string());
  if (int(rig_positions.size()) != 3 * rig.vertex_count)
    throw Error(ErrorKind::kUsage, "evaluate_embedding needs every vertex of the rig (" +
                                       std::to_string(rig.vertex_count) + "), got " +
                                       std::to_string(rig_positions.size() / 3));
  std::vector<float> out;
  out.reserve(3 * embedding.points.size());
  std::vector<double> yaws;
  for (const YawPoints& turned : embedding.by_yaw) yaws.push_back(turned.yaw_deg);
  const YawBlend blend = yaws.empty() ? YawBlend{} : yaw_blend(yaws, view_yaw_deg(pose));
  for (std::size_t i = 0; i < embedding.points.size(); ++i) {
    const EmbeddedPoint& point = embedding.points[i];
    const bool on_surface = point.kind == EmbeddedPoint::Kind::kSurface ||
                            (point.triangle >= 0 && !contour_marches(rig, point, pose));
    Vec3 x = on_surface ? surface_position(rig, point, rig_positions)
                        : vertex(rig_positions, contour_vertex(rig, point, rig_positions, pose));
    if (!embedding.by_yaw.empty() && point.kind == EmbeddedPoint::Kind::kSurface) {
      const auto at = [&](int j) {
        const EmbeddedPoint& turned = embedding.by_yaw[j].points[i];
        return turned.triangle >= 0 ? surface_position(rig, turned, rig_positions) : x;
      };
      const Vec3 a = at(blend.first), b = at(blend.second);
      for (int c = 0; c < 3; ++c) x[c] = (1 - blend.t) * a[c] + blend.t * b[c];
    }
    for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(x[c]));
  }
  return out;
}

void write_landmark_embedding(const fs::path& path, const LandmarkEmbedding& embedding) {
  json::Value points = json::Value::array();
  for (const EmbeddedPoint& point : embedding.points) {
    json::Value entry = json::Value::object();
    if (point.kind == EmbeddedPoint::Kind::kContour) entry = {{"contour", point.contour}, {"index", point.index}};
    if (point.triangle >= 0) {
      entry["triangle"] = point.triangle;
      entry["barycentrics"] = {point.barycentrics[0], point.barycentrics[1]};
    }
    points.push_back(entry);
  }
  json::Value doc = {{"format", std::string(kFormatName) + "/1"},
                     {"layout", embedding.layout},
                     {"topology_hash", embedding.topology_hash},
                     {"producer", {{"plugin", embedding.plugin}, {"model_id", embedding.model_id},
                                   {"renders", embedding.renders}}},
                     {"points", points}};
  if (!embedding.by_yaw.empty()) {
    json::Value by_yaw = json::Value::array();
    for (const YawPoints& turned : embedding.by_yaw) {
      json::Value entries = json::Value::array();
      for (const EmbeddedPoint& point : turned.points)
        entries.push_back(point.triangle < 0 ? json::Value::object()
                                             : json::Value{{"triangle", point.triangle},
                                                           {"barycentrics", {point.barycentrics[0],
                                                                             point.barycentrics[1]}}});
      by_yaw.push_back({{"yaw_deg", turned.yaw_deg}, {"points", entries}});
    }
    doc["by_yaw"] = by_yaw;
  }
  if (!embedding.fit_error_px.empty()) doc["fit_error_px"] = embedding.fit_error_px;
  write_file_atomic(path, json::dump(doc) + "\n");
}

LandmarkEmbedding read_landmark_embedding(const fs::path& path, const Rig& rig) {
  const std::string file = path.string();
  const json::Value doc = json::parse_file(path);
  json::expect_format(doc, file, kFormatName, 1);
  const json::Object root(doc, file);
  root.warn_unknown({"format", "layout", "topology_hash", "producer", "points", "by_yaw", "fit_error_px"});

  LandmarkEmbedding embedding;
  embedding.layout = root.get<std::string>("layout");
  embedding.topology_hash = root.get<std::string>("topology_hash");
  if (embedding.topology_hash != rig.topology_hash)
    throw invalid(root, "topology_hash", "the embedding was calibrated on topology " + embedding.topology_hash +
                                          ", but " + rig.source.string() + " has topology " + rig.topology_hash +
                                          ": recalibrate it (facelab_batch rig calibrate-landmarks)");
  if (const auto producer = root.optional_object("producer")) {
    producer->warn_unknown({"plugin", "model_id", "renders"});
    embedding.plugin = producer->get_or<std::string>("plugin", "");
    embedding.model_id = producer->get_or<std::string>("model_id", "");
    embedding.renders = producer->get_or<int>("renders", 0);
  }
  const std::vector<json::Object> points = root.objects("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json::Object& p = points[i];
    EmbeddedPoint point;
    p.warn_unknown({"contour", "index", "triangle", "barycentrics"});
    if (p.has("contour")) {
      point.kind = EmbeddedPoint::Kind::kContour;
      point.contour = p.get<std::string>("contour");
      point.index = p.get<int>("index");
      const auto it = rig.contours.find(point.contour);
      if (it == rig.contours.end() || !rig.contours.count(point.contour + "_forward"))
        throw invalid(p, "contour", "the rig has no contours '" + point.contour + "' and '" + point.contour +
                                     "_forward'");
      if (point.index < 0 || point.index >= int(it->second.size()))
        throw invalid(p, "index", "contour '" + point.contour + "' has " + std::to_string(it->second.size()) +
                                   " candidate lists");
    }
    // A surface point, or a contour point's anchor.
    if (point.kind == EmbeddedPoint::Kind::kSurface || p.has("triangle")) read_surface_point(p, rig, point);
    embedding.points.push_back(point);
  }
  if (root.has("by_yaw")) {
    for (const json::Object& entry : root.objects("by_yaw")) {
      entry.warn_unknown({"yaw_deg", "points"});
      YawPoints turned;
      turned.yaw_deg = entry.get<double>("yaw_deg");
      if (!embedding.by_yaw.empty() && !(turned.yaw_deg > embedding.by_yaw.back().yaw_deg))
        throw invalid(entry, "yaw_deg", "the yaws of by_yaw must increase");
      const std::vector<json::Object> turned_points = entry.objects("points");
      if (turned_points.size() != embedding.points.size())
        throw invalid(entry, "points", "expected one entry per point (" + std::to_string(points.size()) + ")");
      for (const json::Object& p : turned_points) {
        p.warn_unknown({"triangle", "barycentrics"});
        EmbeddedPoint point;
        if (p.has("triangle")) read_surface_point(p, rig, point);
        turned.points.push_back(point);
      }
      embedding.by_yaw.push_back(std::move(turned));
    }
  }
  if (root.has("fit_error_px")) {
    embedding.fit_error_px = root.get<std::vector<float>>("fit_error_px");
    if (embedding.fit_error_px.size() != embedding.points.size())
      throw invalid(root, "fit_error_px", "expected one entry per point (" + std::to_string(points.size()) + ")")
          ;
  }
  return embedding;
}

fs::path landmark_embedding_cache_path(const Rig& rig, const std::string& plugin, const std::string& model_id) {
  const std::string key =
      Hasher().text(rig.topology_hash).text(plugin).text(model_id).text(std::to_string(kCalibrationRevision)).hex();
  return cache_root() / "landmarks" / (plugin + "-" + key + ".json");
}

std::map<std::string, std::vector<int>> landmark_groups(const std::string& layout) {
  auto range = [](int first, int last) {
    std::vector<int> ids(last - first + 1);
    std::iota(ids.begin(), ids.end(), first);
    return ids;
  };
  if (layout == "ibug68")
    return {{"jaw", range(0, 16)}, {"brows", range(17, 26)}, {"nose", range(27, 35)},
            {"eyes", range(36, 47)}, {"mouth", range(48, 67)}};
  if (layout == "mediapipe478")
    // MediaPipe's face_mesh_connections: FACEMESH_FACE_OVAL, _LEFT/RIGHT_EYEBROW, _LEFT/RIGHT_EYE, _NOSE,
    // _LIPS and the two irises.
    return {{"jaw", {10,  338, 297, 332, 284, 251, 389, 356, 454, 323, 361, 288, 397, 365, 379, 378, 400, 377,
                     152, 148, 176, 149, 150, 136, 172, 58,  132, 93,  234, 127, 162, 21,  54,  103, 67,  109}},
            {"brows", {276, 283, 282, 295, 285, 300, 293, 334, 296, 336, 46, 53, 52, 65, 55, 70, 63, 105, 66, 107}},
            {"eyes", {263, 249, 390, 373, 374, 380, 381, 382, 362, 466, 388, 387, 386, 385, 384, 398,
                      33,  7,   163, 144, 145, 153, 154, 155, 133, 246, 161, 160, 159, 158, 157, 173}},
            {"nose", {168, 6, 197, 195, 5, 4, 1, 19, 94, 2, 98, 97, 326, 327, 294, 278, 344, 440, 275, 45, 220,
                      115, 48, 64}},
            {"mouth", {61,  146, 91,  181, 84,  17,  314, 405, 321, 375, 291, 185, 40,  39,  37,  0,   267, 269,
                       270, 409, 78,  95,  88,  178, 87,  14,  317, 402, 318, 324, 308, 191, 80,  81,  82,  13,
                       312, 311, 310, 415}},
            {"iris", range(468, 477)}};
  return {};
}

}  // namespace facelab
