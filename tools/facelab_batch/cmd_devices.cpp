#include <iomanip>
#include <iostream>

#include "arguments.h"
#include "commands.h"
#include "facelab/compute.h"
#include "facelab/json.h"

namespace facelab::cli {

namespace {
constexpr const char* kHelp = R"(usage: facelab_batch devices [--json]

Lists every OpenCL device of every platform. The device marked '*' is the one FaceLab uses by default
(the GPU with the most compute units, else the first CPU); --device N|NAME|UUID or FACELAB_DEVICE picks
another.

  --json   print the list as JSON
)";
}  // namespace

int run_devices(const std::vector<std::string>& args, const GlobalOptions& global) {
  const Arguments a(args, {}, {"json", "help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const auto devices = compute::list_devices();
  const auto chosen = compute::select_device(global.device);
  if (a.flag("json")) {
    json::Value list = json::Value::array();
    for (const auto& d : devices) {
      list.push_back({{"index", d.index}, {"platform", d.platform}, {"name", d.name},
                      {"type", d.is_gpu ? "gpu" : "cpu"}, {"version", d.version},
                      {"driver_version", d.driver_version}, {"compute_units", d.compute_units},
                      {"global_memory", d.global_memory}, {"local_memory", d.local_memory},
                      {"fp64", d.fp64}, {"int64_extended_atomics", d.int64_extended_atomics},
                      {"uuid", d.uuid}, {"selected", d.index == chosen.index}});
    }
    std::cout << json::dump(list);
    return kExitOk;
  }
  for (const auto& d : devices) {
    std::cout << (d.index == chosen.index ? "* " : "  ") << d.index << "  " << (d.is_gpu ? "gpu" : "cpu")
              << "  " << d.name << "  [" << d.platform << ", " << d.version << ", driver "
              << d.driver_version << "]\n"
              << "      " << d.compute_units << " compute units, "
              << std::fixed << std::setprecision(1) << d.global_memory / double(1 << 30) << " GiB, local "
              << d.local_memory / 1024 << " KiB, fp64 " << (d.fp64 ? "yes" : "no") << ", int64 atomics "
              << (d.int64_extended_atomics ? "extended" : d.int64_base_atomics ? "base" : "no")
              << (d.uuid.empty() ? "" : ", uuid " + d.uuid) << "\n";
  }
  return kExitOk;
}

}  // namespace facelab::cli
