// facelab_batch: the farm CLI. Global options, subcommand dispatch and the mapping of errors to exit codes.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "facelab/error.h"
#include "facelab/log.h"

namespace {

constexpr const char* kHelp = R"(usage: facelab_batch [global options] <command> [arguments]

FaceLab's batch tool: facial performance capture from film plates on OpenCL devices.

commands:
  info SHOT          validate a shot (facelab.shot/1) and summarise plates, camera, actors, rigs, device
  devices            list the OpenCL devices and the one FaceLab would use
  rig info RIG       summarise a rig (facelab.rig/1)
  rig compile RIG    parse a rig's meshes into the compiled cache
  rig eval ...       evaluate a rig on the device against its C++ twin (see 'rig --help')
  landmarks SHOT|PLATE --plugin NAME --out DIR
                     detect faces and landmarks per frame: landmarks.json and overlay PNGs
  plugins            list the plugins found on the search path and any refused, with the reason
  synth --rig RIG --out DIR
                     render a synthetic shot with ground truth: shot.json, EXR plates, gt.json
  solve SHOT --out DIR
                     the photometric solve of every actor: solution.json, albedo, checkpoints
  render SHOT --solution FILE --out DIR
                     review renders: shaded and wireframe overlays (PNG/JPEG), multi-layer EXR

global options:
  --device D         OpenCL device: index (see 'devices'), UUID or name substring
                     (default: $FACELAB_DEVICE, else the GPU with the most compute units, else the CPU)
  --log-level L      debug, info, warning, error or off (default: $FACELAB_LOG_LEVEL, else info)
  -v, --verbose      same as --log-level debug
  -q, --quiet        same as --log-level warning
  -h, --help         this text; '<command> --help' explains a command
  --version          print the version

environment:
  FACELAB_DEVICE, FACELAB_LOG_LEVEL    as the options above
  FACELAB_CACHE      compiled rigs and OpenCL programs (default ~/.cache/facelab)
  POCL_CACHE_DIR     PoCL's kernel cache; PoCL finds no device when it cannot create it
  FACELAB_DUMP_KERNELS=1               print every OpenCL source before it is built
  FACELAB_PLUGIN_PATH                  ':'-separated plugin folders, before <exe>/../lib/facelab/plugins
  FACELAB_DATA_PATH                    ':'-separated data folders (models), before <exe>/../share/facelab

exit codes: 0 success, 1 the job failed (the last log line says why), 2 the command line is wrong.
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace facelab;
  std::vector<std::string> args(argv + 1, argv + argc);
  cli::GlobalOptions global;
  try {
    // Global options may stand anywhere; they are taken out before the subcommand sees its arguments.
    std::vector<std::string> rest;
    bool help = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= args.size()) throw Error(ErrorKind::kUsage, "option " + a + " needs a value");
        return args[++i];
      };
      if (a == "--device") global.device = next();
      else if (a.rfind("--device=", 0) == 0) global.device = a.substr(9);
      else if (a == "--log-level") log::set_level(log::parse_level(next()));
      else if (a == "-v" || a == "--verbose") log::set_level(log::Level::kDebug);
      else if (a == "-q" || a == "--quiet") log::set_level(log::Level::kWarning);
      else if (a == "--version") {
        std::cout << "facelab_batch " << FACELAB_VERSION << "\n";
        return cli::kExitOk;
      } else if ((a == "-h" || a == "--help") && rest.empty()) help = true;
      else rest.push_back(a);
    }
    if (help || rest.empty() || rest[0] == "help") {
      std::cout << kHelp;
      return help || (!rest.empty() && rest[0] == "help") ? cli::kExitOk : cli::kExitUsage;
    }
    const std::string command = rest[0];
    const std::vector<std::string> sub(rest.begin() + 1, rest.end());
    if (command == "info") return cli::run_info(sub, global);
    if (command == "devices") return cli::run_devices(sub, global);
    if (command == "rig") return cli::run_rig(sub, global);
    if (command == "landmarks") return cli::run_landmarks(sub, global);
    if (command == "plugins") return cli::run_plugins(sub, global);
    if (command == "synth") return cli::run_synth(sub, global);
    if (command == "render") return cli::run_render(sub, global);
    if (command == "solve") return cli::run_solve(sub, global);
    throw Error(ErrorKind::kUsage, "unknown command '" + command + "' (see facelab_batch --help)");
  } catch (const Error& e) {
    log::error(e.what());
    return e.kind() == ErrorKind::kUsage ? cli::kExitUsage : cli::kExitError;
  } catch (const std::exception& e) {
    log::error("unexpected failure: ", e.what());
    return cli::kExitError;
  }
}
