#include "facelab/plugin_host.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

#include "facelab/error.h"
#include "facelab/log.h"
#include "facelab/plugin/abi.h"
#include "facelab/plugin/landmarks.h"
#include "facelab/plugin/loss.h"
#include "host_callbacks.h"

namespace fs = std::filesystem;

// What facelab_plugin_register fills: the registrations of one library, kept only if it succeeds.
struct facelab_registry {
  std::vector<const facelab_landmark_detector*> detectors;
  std::vector<const facelab_loss_term*> loss_terms;
  std::string problem;  // why a registration was turned down
};

namespace facelab {
namespace {

// The first ABI version's descriptor ends before set_frame; older plugins have that size.
constexpr std::size_t kMinDetectorSize = offsetof(facelab_landmark_detector, set_frame);

std::vector<fs::path> split_path_list(const char* list) {
  std::vector<fs::path> out;
  if (!list) return out;
  std::stringstream in(list);
  std::string part;
  while (std::getline(in, part, ':'))
    if (!part.empty()) out.emplace_back(part);
  return out;
}

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::string abi_text(uint32_t version) {
  return std::to_string(version >> 16) + "." + std::to_string(version & 0xffffu);
}

// Every check a registration must pass; the descriptor is the plugin's, so nothing in it is trusted.
std::string check_descriptor(const facelab_landmark_detector* d) {
  if (!d) return "a null descriptor";
  if (d->struct_size < kMinDetectorSize)
    return "a descriptor of " + std::to_string(d->struct_size) + " bytes (ABI 1.0 has " +
           std::to_string(kMinDetectorSize) + ")";
  if (!d->name || !*d->name) return "a detector without a name";
  const std::string name = d->name;
  if (!d->version || !d->layout || !*d->layout) return "detector '" + name + "' without a version or layout";
  if (d->point_count == 0) return "detector '" + name + "' with no points";
  if (d->dimensions != 2 && d->dimensions != 3)
    return "detector '" + name + "' with " + std::to_string(d->dimensions) + " dimensions (2 or 3)";
  if (!d->create || !d->destroy || !d->detect || !d->predict || !d->model_id)
    return "detector '" + name + "' without create, destroy, model_id, detect or predict";
  return {};
}

// The first loss-term descriptor (ABI 1.2) is the whole struct.
constexpr std::size_t kMinLossTermSize = sizeof(facelab_loss_term);

std::string check_loss_term(const facelab_loss_term* t) {
  if (!t) return "a null loss term";
  if (t->struct_size < kMinLossTermSize)
    return "a loss term of " + std::to_string(t->struct_size) + " bytes (ABI 1.2 has " +
           std::to_string(kMinLossTermSize) + ")";
  if (!t->name || !*t->name) return "a loss term without a name";
  const std::string name = t->name;
  if (!t->version) return "loss term '" + name + "' without a version";
  if (!t->create || !t->destroy) return "loss term '" + name + "' without create or destroy";
  if (t->blocks == 0 || (t->blocks & ~0x7fu)) return "loss term '" + name + "' with unknown parameter blocks";
  if (t->kind == FACELAB_LOSS_DEVICE) {
    if (!t->device_source || !t->sample)
      return "device loss term '" + name + "' without device_source or sample";
  } else if (t->kind == FACELAB_LOSS_HOST) {
    if (!t->residual_count || !t->evaluate)
      return "host loss term '" + name + "' without residual_count or evaluate";
  } else {
    return "loss term '" + name + "' of unknown kind " + std::to_string(t->kind);
  }
  return {};
}

int register_loss_term(facelab_registry* registry, const facelab_loss_term* term) {
  if (!registry) return FACELAB_BAD_ARGUMENT;
  std::string problem = check_loss_term(term);
  if (problem.empty()) {
    for (const auto* other : registry->loss_terms)
      if (std::strcmp(other->name, term->name) == 0) problem = "loss term '" + std::string(term->name) + "' twice";
  }
  if (!problem.empty()) {
    registry->problem = "it registered " + problem;
    host::set_error(nullptr, registry->problem.c_str());
    return FACELAB_BAD_ARGUMENT;
  }
  registry->loss_terms.push_back(term);
  return FACELAB_OK;
}

int register_landmark_detector(facelab_registry* registry, const facelab_landmark_detector* detector) {
  if (!registry) return FACELAB_BAD_ARGUMENT;
  std::string problem = check_descriptor(detector);
  if (problem.empty()) {
    for (const auto* other : registry->detectors)
      if (std::strcmp(other->name, detector->name) == 0)
        problem = "detector '" + std::string(detector->name) + "' twice";
  }
  if (!problem.empty()) {
    registry->problem = "it registered " + problem;
    host::set_error(nullptr, registry->problem.c_str());
    return FACELAB_BAD_ARGUMENT;
  }
  registry->detectors.push_back(detector);
  return FACELAB_OK;
}

// One plugin library, loaded once per process and never unloaded: descriptors and the host table that
// plugins keep pointers to must outlive every instance.
struct Library {
  fs::path path;
  host::Context context;
  facelab_host_api api{};
  std::vector<const facelab_landmark_detector*> detectors;
  std::vector<const facelab_loss_term*> loss_terms;
  std::string refusal;  // empty when usable
};

std::string library_name(const fs::path& path) {
  std::string stem = path.stem().string();
  return stem.rfind("facelab_", 0) == 0 ? stem.substr(8) : stem;
}

void load(Library& lib) {
  const std::string file = lib.path.string();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    lib.refusal = file + ": cannot be loaded: " + (why ? why : "unknown dlopen failure");
    return;
  }
  auto version_fn = reinterpret_cast<facelab_plugin_abi_version_fn>(dlsym(handle, "facelab_plugin_abi_version"));
  if (!version_fn) {
    lib.refusal = file + ": not a FaceLab plugin (no facelab_plugin_abi_version symbol)";
    return;
  }
  const uint32_t version = version_fn();
  if ((version >> 16) != FACELAB_PLUGIN_ABI_MAJOR) {
    lib.refusal = file + ": built for plugin ABI " + abi_text(version) + ", this FaceLab has ABI " +
                  abi_text(FACELAB_PLUGIN_ABI_VERSION) + " (the major versions must match)";
    return;
  }
  auto register_fn = reinterpret_cast<facelab_plugin_register_fn>(dlsym(handle, "facelab_plugin_register"));
  if (!register_fn) {
    lib.refusal = file + ": no facelab_plugin_register symbol";
    return;
  }
  lib.context.name = library_name(lib.path);
  lib.api.struct_size = sizeof(facelab_host_api);
  lib.api.abi_version = FACELAB_PLUGIN_ABI_VERSION;
  lib.api.host = &lib.context;
  lib.api.log = host::log;
  lib.api.set_error = host::set_error;
  lib.api.find_data_file = host::find_data_file;
  lib.api.register_landmark_detector = register_landmark_detector;
  lib.api.register_loss_term = register_loss_term;

  facelab_registry registry;
  host::clear_error();
  const int status = register_fn(&lib.api, &registry);
  if (status != FACELAB_OK) {
    const std::string text = host::last_error();
    lib.refusal = file + ": facelab_plugin_register failed (status " + std::to_string(status) + ")" +
                  (text.empty() ? std::string() : ": " + text);
    return;
  }
  if (!registry.problem.empty()) {
    lib.refusal = file + ": " + registry.problem;
    return;
  }
  lib.detectors = std::move(registry.detectors);
  lib.loss_terms = std::move(registry.loss_terms);
}

const Library& library(const fs::path& path) {
  static std::mutex mutex;
  static std::map<fs::path, std::unique_ptr<Library>> libraries;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = libraries[path];
  if (!slot) {
    slot = std::make_unique<Library>();
    slot->path = path;
    load(*slot);
  }
  return *slot;
}

std::vector<fs::path> plugin_files(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.path().extension() == ".so" && entry.is_regular_file(ec)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<fs::path> default_plugin_search_path() {
  std::vector<fs::path> path = split_path_list(std::getenv("FACELAB_PLUGIN_PATH"));
  const fs::path exe = executable_dir();
  if (!exe.empty()) path.push_back((exe / ".." / "lib" / "facelab" / "plugins").lexically_normal());
  return path;
}

std::optional<fs::path> find_data_file(const std::string& relative) {
  std::vector<fs::path> roots = split_path_list(std::getenv("FACELAB_DATA_PATH"));
  const fs::path exe = executable_dir();
  if (!exe.empty()) roots.push_back(exe / ".." / "share" / "facelab");
  roots.emplace_back(FACELAB_SOURCE_DATA_DIR);
  std::error_code ec;
  for (const auto& root : roots) {
    const fs::path candidate = (root / relative).lexically_normal();
    if (fs::is_regular_file(candidate, ec)) return fs::absolute(candidate, ec);
  }
  return std::nullopt;
}

PluginHost::PluginHost(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {
  std::vector<fs::path> seen;
  for (const auto& folder : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
      log::debug("plugin folder ", folder.string(), " does not exist");
      continue;
    }
    for (const auto& file : plugin_files(folder)) {
      const fs::path canonical = fs::weakly_canonical(file, ec);
      if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) continue;
      seen.push_back(canonical);
      const Library& lib = library(canonical);
      if (!lib.refusal.empty()) {
        refused_.push_back({canonical, lib.refusal});
        continue;
      }
      for (const auto* d : lib.detectors) {
        auto known = registered_.find(d->name);
        if (known != registered_.end()) {
          refused_.push_back({canonical, canonical.string() + ": landmark detector '" + d->name +
                                             "' is already provided by " +
                                             landmark_detector(d->name).library.string()});
          continue;
        }
        registered_[d->name] = {d, &lib.api};
        detectors_.push_back({d->name, d->version, d->layout, d->description ? d->description : "",
                              static_cast<int>(d->point_count), static_cast<int>(d->dimensions), canonical});
      }
      for (const auto* t : lib.loss_terms) {
        if (registered_losses_.count(t->name)) {
          refused_.push_back({canonical, canonical.string() + ": loss term '" + t->name +
                                             "' is already provided by " + loss_term(t->name).library.string()});
          continue;
        }
        registered_losses_[t->name] = {t, &lib.api};
        LossTermInfo info{t->name, t->version, t->description ? t->description : "",
                          t->kind == FACELAB_LOSS_DEVICE, t->blocks, {}, canonical};
        for (const char* const* key = t->config_keys; key && *key; ++key) info.config_keys.emplace_back(*key);
        loss_terms_.push_back(std::move(info));
      }
    }
  }
}

const LossTermInfo& PluginHost::loss_term(const std::string& name) const {
  for (const auto& t : loss_terms_)
    if (t.name == name) return t;
  std::string available, folders;
  for (const auto& t : loss_terms_) available += (available.empty() ? "" : ", ") + t.name;
  for (const auto& f : search_path_) folders += (folders.empty() ? "" : ":") + f.string();
  throw Error(ErrorKind::kPlugin, "no loss term plugin '" + name + "' (found: " +
                                      (available.empty() ? "none" : available) + "; search path " + folders +
                                      "; see 'facelab_batch plugins')");
}

const LandmarkDetectorInfo& PluginHost::landmark_detector(const std::string& name) const {
  for (const auto& d : detectors_)
    if (d.name == name) return d;
  std::string available, folders;
  for (const auto& d : detectors_) available += (available.empty() ? "" : ", ") + d.name;
  for (const auto& f : search_path_) folders += (folders.empty() ? "" : ":") + f.string();
  throw Error(ErrorKind::kPlugin, "no landmark plugin '" + name + "' (found: " +
                                      (available.empty() ? "none" : available) + "; search path " + folders +
                                      "; see 'facelab_batch plugins')");
}

}  // namespace facelab
