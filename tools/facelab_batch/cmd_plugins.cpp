#include <iostream>

#include "arguments.h"
#include "commands.h"
#include "facelab/json.h"
#include "facelab/plugin_host.h"

namespace facelab::cli {

namespace {
constexpr const char* kHelp = R"(usage: facelab_batch plugins [--json]

Lists the plugins found on the search path ($FACELAB_PLUGIN_PATH, then <exe>/../lib/facelab/plugins; never a
shot's or plate's folder): each landmark detector with its version, layout and library, each loss term with
its kind (device: a per-sample function compiled into the linearisation kernel; host: sparse residuals), the
parameter blocks it touches and its config keys, and every library that was refused with the reason (another
ABI major, no entry point, a failed registration, a duplicate name).

  --json   print the listing as JSON
)";
}  // namespace

int run_plugins(const std::vector<std::string>& args, const GlobalOptions&) {
  const Arguments a(args, {}, {"json", "help"});
  if (a.flag("help")) {
    std::cout << kHelp;
    return kExitOk;
  }
  const PluginHost host;
  if (a.flag("json")) {
    json::Value out = {{"search_path", json::Value::array()}, {"plugins", json::Value::array()},
                       {"refused", json::Value::array()}};
    for (const auto& folder : host.search_path()) out["search_path"].push_back(folder.string());
    for (const auto& d : host.landmark_detectors())
      out["plugins"].push_back({{"name", d.name}, {"kind", "landmarks"}, {"version", d.version},
                                {"layout", d.layout}, {"points", d.point_count}, {"dimensions", d.dimensions},
                                {"description", d.description}, {"library", d.library.string()}});
    for (const auto& t : host.loss_terms())
      out["plugins"].push_back({{"name", t.name}, {"kind", "loss"}, {"version", t.version},
                                {"device", t.device}, {"blocks", t.blocks}, {"config_keys", t.config_keys},
                                {"description", t.description}, {"library", t.library.string()}});
    for (const auto& r : host.refused())
      out["refused"].push_back({{"library", r.library.string()}, {"reason", r.reason}});
    std::cout << json::dump(out);
    return kExitOk;
  }
  std::cout << "search path\n";
  for (const auto& folder : host.search_path()) std::cout << "  " << folder.string() << "\n";
  std::cout << "landmark detectors\n";
  if (host.landmark_detectors().empty()) std::cout << "  (none)\n";
  for (const auto& d : host.landmark_detectors())
    std::cout << "  " << d.name << "  " << d.version << "  " << d.layout << " (" << d.point_count << " points, "
              << d.dimensions << "D)  " << d.library.string() << "\n      " << d.description << "\n";
  std::cout << "loss terms\n";
  if (host.loss_terms().empty()) std::cout << "  (none)\n";
  const char* block_names[] = {"pose", "weights", "light", "albedo", "identity", "specular", "key"};
  for (const auto& t : host.loss_terms()) {
    std::string blocks;
    for (int b = 0; b < 7; ++b)
      if (t.blocks & (1u << b)) blocks += (blocks.empty() ? "" : "+") + std::string(block_names[b]);
    std::cout << "  " << t.name << "  " << t.version << "  " << (t.device ? "device" : "host") << " (" << blocks
              << ")  " << t.library.string() << "\n      " << t.description << "\n";
    for (const auto& key : t.config_keys) std::cout << "      " << key << "\n";
  }
  if (!host.refused().empty()) {
    std::cout << "refused\n";
    for (const auto& r : host.refused()) std::cout << "  " << r.reason << "\n";
  }
  return kExitOk;
}

}  // namespace facelab::cli
