#include "facelab/solution.h"

#include <cmath>
#include <set>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormatName = "facelab.solution";

// The stored 3×4 matrix is a convenience copy of [R | t]; one that disagrees was edited by hand or written
// by a broken tool, and which of the two was meant cannot be known.
constexpr double kMatrixTolerance = 1e-6;

// nlohmann writes NaN and infinity as null, which would read back as "absent": refuse them instead.
double finite(double value, const std::string& file, const std::string& key) {
  if (!std::isfinite(value)) throw Error(ErrorKind::kValidation, "is not a finite number").file(file).key(key);
  return value;
}

json::Value write_vector(const std::vector<double>& values, const std::string& file, const std::string& key) {
  json::Value out = json::Value::array();
  for (std::size_t i = 0; i < values.size(); ++i)
    out.push_back(finite(values[i], file, key + "[" + std::to_string(i) + "]"));
  return out;
}

json::Value write_vec3(const Vec3& v, const std::string& file, const std::string& key) {
  return write_vector({v[0], v[1], v[2]}, file, key);
}

json::Value write_light(const std::optional<Light>& light, const std::string& file, const std::string& key) {
  if (!light) return nullptr;
  if (light->size() != 9)
    throw Error(ErrorKind::kValidation, "has " + std::to_string(light->size()) + " rows, expected 9")
        .file(file)
        .key(key);
  json::Value out = json::Value::array();
  for (std::size_t k = 0; k < 9; ++k)
    out.push_back(write_vec3((*light)[k], file, key + "[" + std::to_string(k) + "]"));
  return out;
}

json::Value write_key(const std::optional<KeyLight>& key, const std::string& file, const std::string& key_path) {
  if (!key) return nullptr;
  const auto vector = [&](const std::array<float, 3>& v, const std::string& name) {
    return write_vector({v[0], v[1], v[2]}, file, key_path + "." + name);
  };
  return {{"direction", vector(key->direction, "direction")}, {"radiance", vector(key->radiance, "radiance")}};
}

json::Value write_optional(const std::optional<double>& value, const std::string& file, const std::string& key) {
  if (!value) return nullptr;
  return finite(*value, file, key);
}

json::Value write_frame(const SolvedFrame& f, std::size_t expression_count, const std::string& file,
                        const std::string& key) {
  json::Value out = {{"frame", f.frame}, {"status", to_string(f.status)}};
  if (!f.reason.empty()) out["reason"] = f.reason;
  if (f.status == FrameStatus::kOk) {
    if (!f.pose) throw Error(ErrorKind::kValidation, "an ok frame needs a pose").file(file).key(key + ".pose");
    if (f.weights.size() != expression_count)
      throw Error(ErrorKind::kValidation, "has " + std::to_string(f.weights.size()) +
                                              " weights, expected one per expression (" +
                                              std::to_string(expression_count) + ")")
          .file(file)
          .key(key + ".weights");
    const Mat3 r = f.pose->matrix();
    json::Value matrix = json::Value::array();
    for (int i = 0; i < 3; ++i) matrix.push_back({r[i][0], r[i][1], r[i][2], f.pose->translation[i]});
    out["pose"] = {{"rotation", write_vec3(f.pose->rotation, file, key + ".pose.rotation")},
                   {"translation", write_vec3(f.pose->translation, file, key + ".pose.translation")},
                   {"matrix", matrix}};
    out["weights"] = write_vector(f.weights, file, key + ".weights");
  } else {
    out["pose"] = nullptr;
    out["weights"] = nullptr;
  }
  out["light"] = write_light(f.light, file, key + ".light");
  out["key"] = write_key(f.key, file, key + ".key");
  out["cost"] = write_optional(f.cost, file, key + ".cost");
  out["landmark_error_px"] = write_optional(f.landmark_error_px, file, key + ".landmark_error_px");
  return out;
}

Vec3 read_vec3(const json::Object& o, const std::string& key) {
  const auto v = o.get<std::vector<double>>(key);
  if (v.size() != 3) throw o.error(key, "has " + std::to_string(v.size()) + " values, expected 3");
  return {v[0], v[1], v[2]};
}

std::optional<Light> read_light(const json::Object& o, const std::string& key) {
  if (!o.has(key)) return std::nullopt;
  const json::Value& rows = o.raw(key);
  if (!rows.is_array() || rows.size() != 9) throw o.error(key, "expected 9 rows of [r, g, b] or null");
  Light light(9);
  for (std::size_t k = 0; k < 9; ++k) {
    const std::string row_key = key + "[" + std::to_string(k) + "]";
    if (!rows[k].is_array() || rows[k].size() != 3) throw o.error(row_key, "expected [r, g, b]");
    for (std::size_t c = 0; c < 3; ++c) {
      if (!rows[k][c].is_number()) throw o.error(row_key + "[" + std::to_string(c) + "]", "expected a number");
      light[k][c] = rows[k][c].get<double>();
    }
  }
  return light;
}

std::array<float, 3> read_triple(const json::Object& o, const std::string& key) {
  const json::Value& v = o.raw(key);
  if (!v.is_array() || v.size() != 3) throw o.error(key, "expected 3 numbers");
  std::array<float, 3> out{};
  for (std::size_t c = 0; c < 3; ++c) {
    if (!v[c].is_number()) throw o.error(key + "[" + std::to_string(c) + "]", "expected a number");
    out[c] = static_cast<float>(v[c].get<double>());
  }
  return out;
}

// The key light {direction, radiance} (docs/formats.md); absent or null: no key.
std::optional<KeyLight> read_key(const json::Object& o, const std::string& key) {
  if (!o.has(key)) return std::nullopt;
  const json::Object k = o.object(key);
  k.warn_unknown({"direction", "radiance"});
  KeyLight light;
  const std::array<float, 3> direction = read_triple(k, "direction");
  try {
    light.direction = normalised_direction(direction, "the key's direction");
  } catch (Error& e) {
    throw std::move(e.file(k.file()).key(k.key_path("direction")));
  }
  light.radiance = read_triple(k, "radiance");
  for (int c = 0; c < 3; ++c)
    if (!(light.radiance[c] >= 0.0f))
      throw k.error("radiance[" + std::to_string(c) + "]", "the key's radiance must not be negative");
  return light;
}

Pose read_pose(const json::Object& frame) {
  const json::Object p = frame.object("pose");
  p.warn_unknown({"rotation", "translation", "matrix"});
  Pose pose;
  pose.rotation = read_vec3(p, "rotation");
  pose.translation = read_vec3(p, "translation");
  if (p.has("matrix")) {
    const json::Value& m = p.raw("matrix");
    if (!m.is_array() || m.size() != 3) throw p.error("matrix", "expected 3 rows of 4 numbers");
    const Mat3 r = pose.matrix();
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string row_key = "matrix[" + std::to_string(i) + "]";
      if (!m[i].is_array() || m[i].size() != 4) throw p.error(row_key, "expected 4 numbers");
      for (std::size_t j = 0; j < 4; ++j) {
        if (!m[i][j].is_number()) throw p.error(row_key + "[" + std::to_string(j) + "]", "expected a number");
        const double expected = j < 3 ? r[i][j] : pose.translation[i];
        if (std::abs(m[i][j].get<double>() - expected) > kMatrixTolerance * std::max(1.0, std::abs(expected)))
          throw p.error("matrix", "disagrees with rotation and translation (R = Exp(r)·diag(1, -1, -1))");
      }
    }
  }
  return pose;
}

SolvedFrame read_frame(const json::Object& o, std::size_t expression_count) {
  o.warn_unknown({"frame", "status", "reason", "pose", "weights", "light", "key", "cost", "landmark_error_px"});
  SolvedFrame f;
  f.frame = o.get<int>("frame");
  try {
    f.status = parse_frame_status(o.get<std::string>("status"));
  } catch (Error& e) {
    throw std::move(e.file(o.file()).key(o.key_path("status")));
  }
  f.reason = o.get_or<std::string>("reason", "");
  if (f.status == FrameStatus::kOk) {
    if (!o.has("pose")) throw o.error("pose", "an ok frame needs a pose");
    f.pose = read_pose(o);
    f.weights = o.get<std::vector<double>>("weights");
    if (f.weights.size() != expression_count)
      throw o.error("weights", "has " + std::to_string(f.weights.size()) +
                                   " values: count differs from expressions (" +
                                   std::to_string(expression_count) + ")");
  } else {
    if (o.has("pose")) throw o.error("pose", "must be null for a frame that is not ok");
    if (o.has("weights")) throw o.error("weights", "must be null for a frame that is not ok");
  }
  f.light = read_light(o, "light");
  f.key = read_key(o, "key");
  f.cost = o.get_optional<double>("cost");
  f.landmark_error_px = o.get_optional<double>("landmark_error_px");
  return f;
}

SolvedActor read_actor(const json::Object& o) {
  o.warn_unknown(
      {"name", "rig", "rig_hash", "expressions", "identity", "albedo", "light", "key", "specular", "frames"});
  SolvedActor a;
  a.name = o.get<std::string>("name");
  a.rig = o.get<std::string>("rig");
  a.rig_hash = o.get_or<std::string>("rig_hash", "");
  a.expressions = o.get<std::vector<std::string>>("expressions");
  a.identity = o.get_or<std::vector<double>>("identity", {});
  a.albedo = o.get_or<std::string>("albedo", "");
  a.light = read_light(o, "light");
  a.key = read_key(o, "key");
  a.specular = o.get_or<double>("specular", 1.0);
  if (!(a.specular >= 0)) throw o.error("specular", "the specular lobe's scale must not be negative");
  std::set<int> seen;
  for (const json::Object& frame : o.objects("frames")) {
    a.frames.push_back(read_frame(frame, a.expressions.size()));
    if (!seen.insert(a.frames.back().frame).second)
      throw frame.error("frame", "frame " + std::to_string(a.frames.back().frame) + " appears twice");
  }
  return a;
}

Intrinsics read_camera(const json::Object& root) {
  const json::Object c = root.object("camera");
  c.warn_unknown({"fx", "fy", "cx", "cy", "width", "height", "distortion"});
  Intrinsics k;
  k.fx = c.get<double>("fx");
  k.fy = c.get<double>("fy");
  k.cx = c.get<double>("cx");
  k.cy = c.get<double>("cy");
  k.width = c.get<int>("width");
  k.height = c.get<int>("height");
  if (const auto d = c.optional_object("distortion")) {
    d->warn_unknown({"model", "k1", "k2"});
    if (d->get<std::string>("model") != "opencv_radial") throw d->error("model", "expected \"opencv_radial\"");
    k.distortion = Distortion{d->get_or<double>("k1", 0.0), d->get_or<double>("k2", 0.0)};
  }
  return k;
}

}  // namespace

const char* to_string(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kNoFace: return "no_face";
    case FrameStatus::kOccluded: return "occluded";
    case FrameStatus::kFailed: return "failed";
  }
  return "unknown";
}

FrameStatus parse_frame_status(const std::string& text) {
  if (text == "ok") return FrameStatus::kOk;
  if (text == "no_face") return FrameStatus::kNoFace;
  if (text == "occluded") return FrameStatus::kOccluded;
  if (text == "failed") return FrameStatus::kFailed;
  throw Error(ErrorKind::kFormat, "unknown frame status '" + text + "': expected ok, no_face, occluded or failed");
}

const SolvedFrame* SolvedActor::find_frame(int frame) const {
  for (const SolvedFrame& f : frames)
    if (f.frame == frame) return &f;
  return nullptr;
}

const SolvedActor* Solution::find_actor(const std::string& name) const {
  for (const SolvedActor& a : actors)
    if (a.name == name) return &a;
  return nullptr;
}

Solution read_solution(const fs::path& path) {
  const std::string file = path.string();
  const json::Value doc = json::parse_file(path);
  json::expect_format(doc, file, kFormatName, 1);
  const json::Object root(doc, file);
  root.warn_unknown({"format", "shot", "producer", "camera", "actors"});
  Solution s;
  s.shot = root.get_or<std::string>("shot", "");
  s.producer = root.get_or<std::string>("producer", "");
  s.camera = read_camera(root);
  std::set<std::string> names;
  for (const json::Object& actor : root.objects("actors")) {
    s.actors.push_back(read_actor(actor));
    if (!names.insert(s.actors.back().name).second)
      throw actor.error("name", "actor '" + s.actors.back().name + "' appears twice");
  }
  return s;
}

void write_solution(const fs::path& path, const Solution& s) {
  const std::string file = path.string();
  json::Value camera = {{"fx", finite(s.camera.fx, file, "camera.fx")},
                        {"fy", finite(s.camera.fy, file, "camera.fy")},
                        {"cx", finite(s.camera.cx, file, "camera.cx")},
                        {"cy", finite(s.camera.cy, file, "camera.cy")},
                        {"width", s.camera.width},
                        {"height", s.camera.height}};
  if (s.camera.distortion)
    camera["distortion"] = {{"model", "opencv_radial"},
                            {"k1", finite(s.camera.distortion->k1, file, "camera.distortion.k1")},
                            {"k2", finite(s.camera.distortion->k2, file, "camera.distortion.k2")}};
  json::Value actors = json::Value::array();
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.actors.size(); ++i) {
    const SolvedActor& a = s.actors[i];
    const std::string key = "actors[" + std::to_string(i) + "]";
    if (!names.insert(a.name).second)
      throw Error(ErrorKind::kValidation, "actor '" + a.name + "' appears twice").file(file).key(key + ".name");
    json::Value frames = json::Value::array();
    std::set<int> seen;
    for (std::size_t j = 0; j < a.frames.size(); ++j) {
      const std::string frame_key = key + ".frames[" + std::to_string(j) + "]";
      if (!seen.insert(a.frames[j].frame).second)
        throw Error(ErrorKind::kValidation, "frame " + std::to_string(a.frames[j].frame) + " appears twice")
            .file(file)
            .key(frame_key + ".frame");
      frames.push_back(write_frame(a.frames[j], a.expressions.size(), file, frame_key));
    }
    actors.push_back({{"name", a.name},
                      {"rig", a.rig},
                      {"rig_hash", a.rig_hash},
                      {"expressions", a.expressions},
                      {"identity", write_vector(a.identity, file, key + ".identity")},
                      {"albedo", a.albedo.empty() ? json::Value(nullptr) : json::Value(a.albedo)},
                      {"light", write_light(a.light, file, key + ".light")},
                      {"key", write_key(a.key, file, key + ".key")},
                      {"specular", a.specular},
                      {"frames", frames}});
  }
  const json::Value doc = {{"format", std::string(kFormatName) + "/1"},
                           {"shot", s.shot},
                           {"producer", s.producer},
                           {"camera", camera},
                           {"actors", actors}};
  write_file_atomic(path, json::dump(doc));
}

}  // namespace facelab
