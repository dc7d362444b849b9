#include <iomanip>
#include <iostream>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/json.h"
#include "facelab/rig.h"
#include "facelab/shot.h"

namespace facelab::cli {

namespace {
constexpr const char* kHelp = R"(usage: facelab_batch info SHOT [--json] [--no-rigs]

Reads and validates SHOT (facelab.shot/1): opens its plates, loads every actor's rig (from the compiled
cache when there is one) and names the OpenCL device a solve would use. Any problem is an error naming
the file and key.

  --json      print the summary as JSON
  --no-rigs   do not load the rigs (faster; only checks that the files exist)
)";

json::Value describe(const Shot& shot, bool load_rigs, const std::string& device_spec) {
  Plates plates(shot.plates);
  json::Value out;
  out["shot"] = shot.file.string();
  out["name"] = shot.name;
  out["plates"] = {{"path", shot.plates.path.string()},
                   {"kind", plates.is_movie() ? "movie" : "sequence"},
                   {"available", {plates.first_frame(), plates.last_frame()}},
                   {"width", plates.width()}, {"height", plates.height()},
                   {"colorspace", to_string(plates.colour_space())}};
  out["frames"] = {shot.frames[0], shot.frames[1]};
  out["frame_count"] = shot.frames[1] - shot.frames[0] + 1;
  out["fps"] = static_cast<double>(shot.fps[0]) / static_cast<double>(shot.fps[1]);
  out["camera"] = {{"width", shot.camera.width}, {"height", shot.camera.height}, {"fx", shot.camera.fx},
                   {"fy", shot.camera.fy}, {"cx", shot.camera.cx}, {"cy", shot.camera.cy}};
  out["actors"] = json::Value::array();
  for (const auto& actor : shot.actors) {
    json::Value a = {{"name", actor.name}, {"rig", actor.rig.string()}, {"identity", actor.identity},
                     {"landmarks", actor.landmark_plugin}, {"specular", actor.specular}};
    if (actor.hint) a["hint"] = {{"frame", actor.hint->frame}, {"box", actor.hint->box}};
    if (load_rigs) {
      const Rig rig = load_rig(actor.rig);
      a["rig_info"] = {{"name", rig.name}, {"vertices", rig.vertex_count}, {"faces", rig.face_count},
                       {"triangles", rig.triangle_count()}, {"expressions", rig.expression_count()},
                       {"identity_modes", rig.identity_count()},
                       {"solver_modes", rig.identity_solver_modes}, {"rig_hash", rig.content_hash}};
    }
    out["actors"].push_back(a);
  }
  const auto device = compute::select_device(device_spec);
  out["device"] = {{"index", device.index}, {"name", device.name}, {"platform", device.platform}};
  return out;
}

void print(const json::Value& d) {
  std::cout << "shot      " << d["name"].get<std::string>() << "  (" << d["shot"].get<std::string>() << ")\n"
            << "plates    " << d["plates"]["path"].get<std::string>() << "\n"
            << "          " << d["plates"]["kind"].get<std::string>() << ", "
            << d["plates"]["width"] << "x" << d["plates"]["height"] << ", frames "
            << d["plates"]["available"][0] << "-" << d["plates"]["available"][1] << ", "
            << d["plates"]["colorspace"].get<std::string>() << ", " << std::setprecision(5)
            << d["fps"].get<double>() << " fps\n"
            << "solve     frames " << d["frames"][0] << "-" << d["frames"][1] << " ("
            << d["frame_count"] << " frames)\n"
            << "camera    " << d["camera"]["width"] << "x" << d["camera"]["height"] << "  fx "
            << std::setprecision(6) << d["camera"]["fx"].get<double>() << "  fy "
            << d["camera"]["fy"].get<double>() << "  cx " << d["camera"]["cx"].get<double>() << "  cy "
            << d["camera"]["cy"].get<double>() << "\n";
  for (const auto& a : d["actors"]) {
    std::cout << "actor     " << a["name"].get<std::string>() << "  identity "
              << a["identity"].get<std::string>() << "  landmarks "
              << (a["landmarks"].get<std::string>().empty() ? "(default)" : a["landmarks"].get<std::string>())
              << "  specular " << a["specular"].get<double>() << "\n          rig " << a["rig"].get<std::string>() << "\n";
    if (a.contains("hint"))
      std::cout << "          hint frame " << a["hint"]["frame"] << " box " << a["hint"]["box"].dump() << "\n";
    if (a.contains("rig_info")) {
      const auto& r = a["rig_info"];
      std::cout << "          " << r["vertices"] << " vertices, " << r["triangles"] << " triangles, "
                << r["expressions"] << " expressions, " << r["identity_modes"] << " identity modes ("
                << r["solver_modes"] << " solved), hash " << r["rig_hash"].get<std::string>() << "\n";
    }
  }
  std::cout << "device    " << d["device"]["index"] << ": " << d["device"]["name"].get<std::string>() << " ["
            << d["device"]["platform"].get<std::string>() << "]\n";
}

}  // namespace

int run_info(const std::vector<std::string>& args, const GlobalOptions& global) {
  const Arguments a(args, {}, {"json", "no-rigs", "help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const Shot shot = read_shot(a.one_positional("SHOT"));
  const json::Value d = describe(shot, !a.flag("no-rigs"), global.device);
  if (a.flag("json"))
    std::cout << json::dump(d);
  else
    print(d);
  return kExitOk;
}

}  // namespace facelab::cli
