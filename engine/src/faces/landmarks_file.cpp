#include "facelab/landmarks_file.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/json.h"

namespace fs = std::filesystem;

namespace facelab {
namespace {

constexpr const char* kFormat = "facelab.landmarks";
constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

std::string index_key(const std::string& key, std::size_t i) { return key + "[" + std::to_string(i) + "]"; }

// A point is null or [u, v] / [u, v, z]; the first non-null point of the file fixes the dimensionality.
void read_points(const json::Object& face, LandmarkFile& out, FaceLandmarks& f, bool& dimensions_known) {
  const json::Value& points = face.raw("points");
  if (!points.is_array()) throw face.error("points", "expected an array of points");
  if (out.point_count == 0) out.point_count = static_cast<int>(points.size());
  if (static_cast<int>(points.size()) != out.point_count)
    throw face.error("points", "has " + std::to_string(points.size()) + " points, earlier faces have " +
                                   std::to_string(out.point_count));
  std::vector<std::array<double, 3>> values;
  std::vector<bool> present;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json::Value& p = points[i];
    const std::string key = index_key("points", i);
    if (p.is_null()) {
      values.push_back({kMissing, kMissing, kMissing});
      present.push_back(false);
      continue;
    }
    if (!p.is_array() || (p.size() != 2 && p.size() != 3) ||
        !std::all_of(p.begin(), p.end(), [](const json::Value& v) { return v.is_number(); }))
      throw face.error(key, "expected null, [u, v] or [u, v, z]");
    if (!dimensions_known) {
      out.dimensions = static_cast<int>(p.size());
      dimensions_known = true;
    }
    if (static_cast<int>(p.size()) != out.dimensions)
      throw face.error(key, "has " + std::to_string(p.size()) + " coordinates, earlier points have " +
                                std::to_string(out.dimensions));
    values.push_back({p[0].get<double>(), p[1].get<double>(), p.size() == 3 ? p[2].get<double>() : 0.0});
    present.push_back(true);
  }
  f.confidence = face.get<std::vector<double>>("confidence");
  if (f.confidence.size() != points.size())
    throw face.error("confidence", "has " + std::to_string(f.confidence.size()) + " values for " +
                                       std::to_string(points.size()) + " points");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!present[i] && f.confidence[i] != 0.0)
      throw face.error(index_key("confidence", i), "a missing point must have confidence 0");
  }
  f.points.clear();
  for (const auto& v : values) f.points.insert(f.points.end(), v.begin(), v.begin() + 3);
}

// Points were gathered as triples before the dimensionality was certain; cut them to `dimensions`.
void compact_points(LandmarkFile& file) {
  if (file.dimensions == 3) return;
  for (auto& frame : file.frames)
    for (auto& face : frame.faces) {
      std::vector<double> uv;
      uv.reserve(face.points.size() / 3 * 2);
      for (std::size_t i = 0; i + 2 < face.points.size(); i += 3) {
        uv.push_back(face.points[i]);
        uv.push_back(face.points[i + 1]);
      }
      face.points = std::move(uv);
    }
}

std::array<double, 4> read_box(const json::Object& face) {
  const auto b = face.get<std::vector<double>>("box");
  if (b.size() != 4) throw face.error("box", "expected [x0, y0, x1, y1]");
  if (!(b[0] < b[2]) || !(b[1] < b[3])) throw face.error("box", "expected x0 < x1 and y0 < y1");
  return {b[0], b[1], b[2], b[3]};
}

void check_face(const LandmarkFile& file, const FaceLandmarks& face, int frame, const fs::path& path) {
  const std::size_t values = static_cast<std::size_t>(file.point_count) * file.dimensions;
  if (face.points.size() != values || face.confidence.size() != static_cast<std::size_t>(file.point_count))
    throw Error(ErrorKind::kValidation, "a face has " + std::to_string(face.points.size()) + " coordinates and " +
                                            std::to_string(face.confidence.size()) + " confidences, the layout " +
                                            file.layout + " needs " + std::to_string(values) + " and " +
                                            std::to_string(file.point_count))
        .file(path.string())
        .frame(frame);
}

json::Value number_or_null(double v) { return std::isfinite(v) ? json::Value(v) : json::Value(nullptr); }

}  // namespace

const LandmarkFrame* LandmarkFile::find(int frame) const {
  auto it = std::lower_bound(frames.begin(), frames.end(), frame,
                             [](const LandmarkFrame& f, int n) { return f.frame < n; });
  return it != frames.end() && it->frame == frame ? &*it : nullptr;
}

LandmarkFile read_landmarks_file(const fs::path& path) {
  const json::Value doc = json::parse_file(path);
  const std::string file = path.string();
  json::expect_format(doc, file, kFormat, 1);
  const json::Object root(doc, file);
  root.warn_unknown({"format", "producer", "image_size", "layout", "frames"});

  LandmarkFile out;
  const json::Object producer = root.object("producer");
  out.producer.plugin = producer.get<std::string>("plugin");
  out.producer.version = producer.get_or<std::string>("version", "");
  out.producer.model_sha256 = producer.get_or<std::string>("model_sha256", "");
  const auto size = root.get<std::vector<int>>("image_size");
  if (size.size() != 2 || size[0] <= 0 || size[1] <= 0)
    throw root.error("image_size", "expected [width, height] with positive numbers");
  out.image_size = {size[0], size[1]};
  out.layout = root.get<std::string>("layout");

  bool dimensions_known = false;
  for (const json::Object& frame : root.objects("frames")) {
    frame.warn_unknown({"frame", "faces"});
    LandmarkFrame f;
    f.frame = frame.get<int>("frame");
    if (!out.frames.empty() && f.frame <= out.frames.back().frame)
      throw frame.error("frame", "frame " + std::to_string(f.frame) + " does not follow frame " +
                                     std::to_string(out.frames.back().frame));
    for (const json::Object& face : frame.objects("faces")) {
      face.warn_unknown({"actor", "track", "box", "presence", "points", "confidence"});
      FaceLandmarks l;
      l.actor = face.get_optional<std::string>("actor");
      l.track = face.get<int>("track");
      l.box = read_box(face);
      l.presence = face.get_optional<double>("presence");
      read_points(face, out, l, dimensions_known);
      f.faces.push_back(std::move(l));
    }
    out.frames.push_back(std::move(f));
  }
  compact_points(out);
  return out;
}

void write_landmarks_file(const fs::path& path, const LandmarkFile& file) {
  if (file.dimensions != 2 && file.dimensions != 3)
    throw Error(ErrorKind::kValidation, "dimensions must be 2 or 3, not " + std::to_string(file.dimensions))
        .file(path.string());
  json::Value frames = json::Value::array();
  for (const auto& frame : file.frames) {
    json::Value faces = json::Value::array();
    for (const auto& face : frame.faces) {
      check_face(file, face, frame.frame, path);
      json::Value points = json::Value::array();
      for (int i = 0; i < file.point_count; ++i) {
        const double* p = &face.points[static_cast<std::size_t>(i) * file.dimensions];
        const bool present = std::all_of(p, p + file.dimensions, [](double v) { return std::isfinite(v); });
        points.push_back(present ? json::Value(std::vector<double>(p, p + file.dimensions)) : json::Value(nullptr));
      }
      faces.push_back({{"actor", face.actor ? json::Value(*face.actor) : json::Value(nullptr)},
                       {"track", face.track},
                       {"box", face.box},
                       {"presence", face.presence ? number_or_null(*face.presence) : json::Value(nullptr)},
                       {"points", std::move(points)},
                       {"confidence", face.confidence}});
    }
    frames.push_back({{"frame", frame.frame}, {"faces", std::move(faces)}});
  }
  const json::Value doc = {{"format", std::string(kFormat) + "/1"},
                           {"producer", {{"plugin", file.producer.plugin},
                                         {"version", file.producer.version},
                                         {"model_sha256", file.producer.model_sha256}}},
                           {"image_size", file.image_size},
                           {"layout", file.layout},
                           {"frames", std::move(frames)}};
  write_file_atomic(path, json::dump(doc));
}

LandmarkFile read_landmarks_csv(const fs::path& path, const std::string& layout, int point_count, int dimensions) {
  const std::string file = path.string();
  std::istringstream in(read_text_file(path));
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) {
      const auto first = cell.find_first_not_of(" \t\r");
      const auto last = cell.find_last_not_of(" \t\r");
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };

  std::string line;
  if (!std::getline(in, line)) throw Error(ErrorKind::kFormat, "empty file: expected a header row").file(file);
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (!column.emplace(header[i], i).second)
      throw Error(ErrorKind::kFormat, "column '" + header[i] + "' appears twice").file(file).key("line 1");
  }
  for (const char* required : {"frame", "point", "u", "v"})
    if (!column.count(required))
      throw Error(ErrorKind::kFormat, std::string("the header has no '") + required + "' column").file(file).key("line 1");
  if ((dimensions == 3) != (column.count("z") > 0))
    throw Error(ErrorKind::kFormat, dimensions == 3 ? "layout " + layout + " is 3D: the header needs a 'z' column"
                                                    : "layout " + layout + " is 2D: the header has a 'z' column")
        .file(file)
        .key("line 1");

  LandmarkFile out;
  out.producer.plugin = "file";
  out.layout = layout;
  out.point_count = point_count;
  out.dimensions = dimensions;
  std::map<int, std::vector<std::pair<std::string, FaceLandmarks>>> frames;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = "line " + std::to_string(line_number);
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      throw Error(ErrorKind::kFormat, "has " + std::to_string(cells.size()) + " cells, the header " +
                                          std::to_string(header.size()))
          .file(file)
          .key(where);
    auto number = [&](const char* name) {
      const std::string& text = cells[column.at(name)];
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw Error(ErrorKind::kFormat, std::string("column '") + name + "': '" + text + "' is not a number")
            .file(file)
            .key(where);
      return v;
    };
    const double frame = number("frame"), point = number("point");
    if (frame != std::floor(frame) || point != std::floor(point) || point < 0 || point >= point_count)
      throw Error(ErrorKind::kFormat, "frame and point must be integers, point in [0, " +
                                          std::to_string(point_count - 1) + "] for " + layout)
          .file(file)
          .key(where);
    const std::string actor = column.count("actor") ? cells[column.at("actor")] : "";
    auto& faces = frames[static_cast<int>(frame)];
    auto it = std::find_if(faces.begin(), faces.end(), [&](const auto& f) { return f.first == actor; });
    if (it == faces.end()) {
      FaceLandmarks face;
      if (!actor.empty()) face.actor = actor;
      face.track = static_cast<int>(faces.size());
      face.points.assign(static_cast<std::size_t>(point_count) * dimensions, kMissing);
      face.confidence.assign(point_count, 0.0);
      faces.emplace_back(actor, std::move(face));
      it = faces.end() - 1;
    }
    FaceLandmarks& face = it->second;
    double* p = &face.points[static_cast<std::size_t>(point) * dimensions];
    p[0] = number("u");
    p[1] = number("v");
    if (dimensions == 3) p[2] = number("z");
    face.confidence[static_cast<std::size_t>(point)] = column.count("confidence") ? number("confidence") : 1.0;
  }

  for (auto& [number, faces] : frames) {
    LandmarkFrame f;
    f.frame = number;
    for (auto& [actor, face] : faces) {
      double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
      for (std::size_t i = 0; i < face.points.size(); i += dimensions) {
        if (!std::isfinite(face.points[i])) continue;
        x0 = std::min(x0, face.points[i]);
        x1 = std::max(x1, face.points[i]);
        y0 = std::min(y0, face.points[i + 1]);
        y1 = std::max(y1, face.points[i + 1]);
      }
      // A single point (or a line of them) still needs a box with area.
      face.box = {x0, y0, std::max(x1, x0 + 1.0), std::max(y1, y0 + 1.0)};
      f.faces.push_back(std::move(face));
    }
    out.frames.push_back(std::move(f));
  }
  return out;
}

}  // namespace facelab
