#include "facelab/shot.h"

#include <cmath>
#include <set>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/log.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormatName = "facelab.shot";

fs::path resolve(const fs::path& folder, const std::string& relative) {
  return (folder / relative).lexically_normal();
}

std::string relative_to(const fs::path& folder, const fs::path& target) {
  const fs::path rel = fs::absolute(target).lexically_normal().lexically_relative(folder);
  return (rel.empty() ? target : rel).generic_string();
}

std::array<long, 2> read_fps(const json::Object& plates) {
  const json::Value& v = plates.raw("fps");
  if (v.is_number_integer()) {
    if (v.get<long>() <= 0) throw plates.error("fps", "must be positive");
    return {v.get<long>(), 1};
  }
  if (v.is_number()) {
    const double fps = v.get<double>();
    if (!(fps > 0.0)) throw plates.error("fps", "must be positive");
    return {std::lround(fps * 1000.0), 1000};
  }
  const auto rational = plates.get<std::vector<long>>("fps");
  if (rational.size() != 2 || rational[0] <= 0 || rational[1] <= 0)
    throw plates.error("fps", "expected a number or [numerator, denominator] of positive integers");
  return {rational[0], rational[1]};
}

ColourSpace read_colour_space(const json::Object& plates) {
  try {
    return parse_colour_space(plates.get<std::string>("colorspace"));
  } catch (Error& e) {
    throw std::move(e.file(plates.file()).key(plates.key_path("colorspace")));
  }
}

Intrinsics read_camera(const json::Object& c) {
  c.warn_unknown({"model", "width", "height", "fx", "fy", "cx", "cy", "fov_y_deg", "pixel_aspect", "distortion"});
  const std::string model = c.get_or<std::string>("model", "pinhole");
  if (model != "pinhole")
    throw c.error("model", "'" + model + "' is not supported: expected \"pinhole\" (a per-frame camera is not "
                           "specified yet)");
  const int width = c.get<int>("width");
  const int height = c.get<int>("height");
  if (width <= 0) throw c.error("width", "must be positive");
  if (height <= 0) throw c.error("height", "must be positive");

  Intrinsics k;
  if (c.has("fov_y_deg")) {
    if (c.has("fx") || c.has("fy"))
      throw c.error("fov_y_deg", "give either fov_y_deg or fx, fy (not both)");
    const double fov = c.get<double>("fov_y_deg");
    if (!(fov > 0.0 && fov < 180.0)) throw c.error("fov_y_deg", "must be in (0, 180) degrees");
    const double aspect = c.get_or<double>("pixel_aspect", 1.0);
    if (!(aspect > 0.0)) throw c.error("pixel_aspect", "must be positive");
    k = Intrinsics::from_fov_y(fov, width, height, aspect);
  } else {
    if (!c.has("fx")) throw c.error("fx", "missing: give fx, fy (cx, cy default to the centre) or fov_y_deg");
    if (c.has("pixel_aspect")) throw c.error("pixel_aspect", "only applies with fov_y_deg (fx, fy include it)");
    k.width = width;
    k.height = height;
    k.fx = c.get<double>("fx");
    k.fy = c.get<double>("fy");
    k.cx = c.get_or<double>("cx", 0.5 * width);
    k.cy = c.get_or<double>("cy", 0.5 * height);
    if (!(k.fx > 0.0)) throw c.error("fx", "must be positive");
    if (!(k.fy > 0.0)) throw c.error("fy", "must be positive");
  }
  if (const auto d = c.optional_object("distortion")) {
    d->warn_unknown({"model", "k1", "k2"});
    const std::string dmodel = d->get<std::string>("model");
    if (dmodel != "opencv_radial") throw d->error("model", "'" + dmodel + "' is not supported: expected \"opencv_radial\"");
    k.distortion = Distortion{d->get_or<double>("k1", 0.0), d->get_or<double>("k2", 0.0)};
  }
  return k;
}

ActorSpec read_actor(const json::Object& a, const fs::path& folder) {
  a.warn_unknown({"name", "rig", "identity", "hint", "landmarks", "specular"});
  ActorSpec actor;
  actor.name = a.get<std::string>("name");
  if (actor.name.empty()) throw a.error("name", "must not be empty");
  actor.rig = resolve(folder, a.get<std::string>("rig"));
  if (!fs::is_regular_file(actor.rig))
    throw Error(ErrorKind::kIo, "rig file not found: " + actor.rig.string()).file(a.file()).key(a.key_path("rig"));
  const std::string identity = a.get_or<std::string>("identity", "unknown");
  if (identity == "unknown" || identity == "rig") {
    actor.identity = identity;
  } else {
    actor.identity = resolve(folder, identity).string();
    if (!fs::is_regular_file(actor.identity))
      throw Error(ErrorKind::kIo, "expected \"unknown\", \"rig\" or the path of a solution; no such file: " +
                                      actor.identity)
          .file(a.file())
          .key(a.key_path("identity"));
  }
  actor.specular = a.get_or<double>("specular", 1.0);
  if (!(actor.specular >= 0 && actor.specular <= kMaxSpecular))
    throw a.error("specular", "the specular lobe's scale must lie in [0, " + std::to_string(int(kMaxSpecular)) +
                                  "] (1: skin's, 0: none)");
  if (const auto h = a.optional_object("hint")) {
    h->warn_unknown({"frame", "box"});
    ActorHint hint;
    hint.frame = h->get<int>("frame");
    const auto box = h->get<std::vector<double>>("box");
    if (box.size() != 4) throw h->error("box", "expected [x0, y0, x1, y1]");
    if (box[2] <= box[0]) throw h->error("box", "x1 must be greater than x0 in [x0, y0, x1, y1]");
    if (box[3] <= box[1]) throw h->error("box", "y1 must be greater than y0 in [x0, y0, x1, y1]");
    hint.box = {box[0], box[1], box[2], box[3]};
    actor.hint = hint;
  }
  if (a.has("landmarks")) {
    const json::Object l = a.object("landmarks");
    actor.landmark_plugin = l.get_or<std::string>("plugin", "");
    actor.landmarks_config = l.value();
  }
  return actor;
}

// A proxy keeps the camera's aspect ratio, up to a pixel of rounding in either direction.
bool is_proportional(int width, int height, int plate_width, int plate_height) {
  const double expected_width = static_cast<double>(plate_height) * width / height;
  const double expected_height = static_cast<double>(plate_width) * height / width;
  return std::abs(plate_width - expected_width) <= 1.0 && std::abs(plate_height - expected_height) <= 1.0;
}

// An error from the plates names the plate's file (and frame); a shot error also names the shot and its key.
[[noreturn]] void rethrow_for_key(const Error& e, const json::Object& o, const std::string& key) {
  Error shot_error(e.kind(), e.what());
  shot_error.file(o.file()).key(o.key_path(key));
  if (e.frame_number()) shot_error.frame(*e.frame_number());
  throw shot_error;
}

void check_against_plates(Shot& shot, const json::Object& root, bool frames_given) {
  const Plates plates(shot.plates);
  const json::Object p = root.object("plates");
  if (!frames_given) shot.frames = {plates.first_frame(), plates.last_frame()};
  if (shot.frames[0] < plates.first_frame() || shot.frames[1] > plates.last_frame())
    throw p.error("frames", "[" + std::to_string(shot.frames[0]) + ", " + std::to_string(shot.frames[1]) +
                                "] is outside the plate's frames [" + std::to_string(plates.first_frame()) +
                                ", " + std::to_string(plates.last_frame()) + "]");
  if (shot.matte) {
    PlateSource matte_source;
    matte_source.path = *shot.matte;
    matte_source.first_frame = shot.plates.first_frame;
    matte_source.colour_space = ColourSpace::kLinear;
    try {
      const Plates matte(matte_source);
      if (matte.width() != plates.width() || matte.height() != plates.height())
        throw p.error("matte", "is " + std::to_string(matte.width()) + "x" + std::to_string(matte.height()) +
                                   " but the plate is " + std::to_string(plates.width()) + "x" +
                                   std::to_string(plates.height()));
    } catch (const Error& e) {
      if (!e.key_name().empty()) throw;
      rethrow_for_key(e, p, "matte");
    }
  }

  const json::Object c = root.object("camera");
  Intrinsics& k = shot.camera;
  if (k.width == plates.width() && k.height == plates.height()) return;
  if (!is_proportional(k.width, k.height, plates.width(), plates.height()))
    throw Error(ErrorKind::kValidation,
                "the camera is " + std::to_string(k.width) + "x" + std::to_string(k.height) + " but the plate is " +
                    std::to_string(plates.width()) + "x" + std::to_string(plates.height()) +
                    ", which is not a proportional proxy")
        .file(c.file())
        .key(c.key_path("width"));
  log::info(c.file(), ": camera is ", k.width, "x", k.height, "; plate is a ", plates.width(), "x",
            plates.height(), " proxy: intrinsics scaled to it");
  k = k.scaled_to(plates.width(), plates.height());
}

}  // namespace

const ActorSpec& Shot::actor(const std::string& name) const {
  for (const ActorSpec& a : actors)
    if (a.name == name) return a;
  std::string known;
  for (const ActorSpec& a : actors) known += (known.empty() ? "" : ", ") + a.name;
  throw Error(ErrorKind::kUsage, "no actor '" + name + "' in the shot (it has: " + known + ")").file(file.string());
}

Shot read_shot(const fs::path& path, bool check_plates) {
  const std::string file = path.string();
  const json::Value doc = json::parse_file(path);
  json::expect_format(doc, file, kFormatName, 1);
  const json::Object root(doc, file);
  root.warn_unknown({"format", "name", "plates", "camera", "actors", "solve"});

  Shot shot;
  shot.file = fs::absolute(path).lexically_normal();
  const fs::path folder = shot.file.parent_path();
  shot.name = root.get<std::string>("name");

  const json::Object p = root.object("plates");
  p.warn_unknown({"path", "first_frame", "frames", "colorspace", "fps", "matte"});
  shot.plates.path = resolve(folder, p.get<std::string>("path"));
  shot.plates.first_frame = p.get_or<int>("first_frame", 1);
  if (p.has("colorspace")) shot.plates.colour_space = read_colour_space(p);
  if (p.has("fps")) shot.fps = read_fps(p);
  if (p.has("matte")) shot.matte = resolve(folder, p.get<std::string>("matte"));
  const bool frames_given = p.has("frames");
  if (frames_given) {
    const auto frames = p.get<std::vector<int>>("frames");
    if (frames.size() != 2) throw p.error("frames", "expected [first, last] (inclusive)");
    if (frames[1] < frames[0])
      throw p.error("frames", "is inverted: last " + std::to_string(frames[1]) + " is before first " +
                                  std::to_string(frames[0]));
    shot.frames = {frames[0], frames[1]};
  } else if (!check_plates) {
    throw p.error("frames", "missing: without opening the plates the frame range must be given");
  }

  shot.camera = read_camera(root.object("camera"));

  std::set<std::string> names;
  for (const json::Object& a : root.objects("actors")) {
    ActorSpec actor = read_actor(a, folder);
    if (!names.insert(actor.name).second)
      throw Error(ErrorKind::kValidation, "actor '" + actor.name + "' appears twice").file(file).key(a.key_path("name"));
    shot.actors.push_back(std::move(actor));
  }
  if (shot.actors.empty()) throw root.error("actors", "the shot needs at least one actor");

  if (root.has("solve")) shot.solve = root.object("solve").value();

  if (check_plates) {
    try {
      check_against_plates(shot, root, frames_given);
    } catch (const Error& e) {
      if (!e.key_name().empty()) throw;
      rethrow_for_key(e, p, "path");
    }
  }

  const auto actor_objects = root.objects("actors");
  for (std::size_t i = 0; i < shot.actors.size(); ++i) {
    const ActorSpec& actor = shot.actors[i];
    if (actor.hint && (actor.hint->frame < shot.frames[0] || actor.hint->frame > shot.frames[1]))
      throw actor_objects[i].object("hint").error(
          "frame", std::to_string(actor.hint->frame) + " is outside the shot's frames [" +
                       std::to_string(shot.frames[0]) + ", " + std::to_string(shot.frames[1]) + "]");
  }
  return shot;
}

void write_shot(const fs::path& path, const Shot& shot) {
  const fs::path folder = fs::absolute(path).lexically_normal().parent_path();
  json::Value plates = {{"path", relative_to(folder, shot.plates.path)},
                        {"first_frame", shot.plates.first_frame},
                        {"frames", {shot.frames[0], shot.frames[1]}},
                        {"fps", {shot.fps[0], shot.fps[1]}}};
  if (shot.plates.colour_space) plates["colorspace"] = to_string(*shot.plates.colour_space);
  if (shot.matte) plates["matte"] = relative_to(folder, *shot.matte);

  const Intrinsics& k = shot.camera;
  json::Value camera = {{"model", "pinhole"}, {"width", k.width}, {"height", k.height},
                        {"fx", k.fx},         {"fy", k.fy},       {"cx", k.cx},
                        {"cy", k.cy}};
  if (k.distortion)
    camera["distortion"] = {{"model", "opencv_radial"}, {"k1", k.distortion->k1}, {"k2", k.distortion->k2}};

  json::Value actors = json::Value::array();
  for (const ActorSpec& a : shot.actors) {
    json::Value actor = {{"name", a.name}, {"rig", relative_to(folder, a.rig)}};
    actor["identity"] = a.identity == "unknown" || a.identity == "rig" ? a.identity : relative_to(folder, a.identity);
    if (a.hint) actor["hint"] = {{"frame", a.hint->frame}, {"box", a.hint->box}};
    actor["specular"] = a.specular;
    json::Value landmarks = a.landmarks_config.is_object() ? a.landmarks_config : json::Value::object();
    if (!a.landmark_plugin.empty()) landmarks["plugin"] = a.landmark_plugin;
    if (!landmarks.empty()) actor["landmarks"] = landmarks;
    actors.push_back(actor);
  }

  const json::Value doc = {{"format", std::string(kFormatName) + "/1"},
                           {"name", shot.name},
                           {"plates", plates},
                           {"camera", camera},
                           {"actors", actors},
                           {"solve", shot.solve}};
  write_file_atomic(path, json::dump(doc));
}

}  // namespace facelab
