#include "host_callbacks.h"

#include <cstring>

#include "facelab/log.h"
#include "facelab/plugin/abi.h"
#include "facelab/plugin_host.h"

namespace facelab::host {
namespace {
// Per thread, because instances run in parallel (one per actor) and each call's error is its own.
thread_local std::string error_text;
}  // namespace

const char* status_text(int status) {
  switch (status) {
    case FACELAB_ERROR: return "error";
    case FACELAB_TRUNCATED: return "truncated";
    case FACELAB_BAD_ARGUMENT: return "bad argument";
    case FACELAB_UNSUPPORTED: return "unsupported";
    default: return "unknown status";
  }
}

void log(void* context, int level, const char* message) {
  const auto* c = static_cast<const Context*>(context);
  const std::string line = (c ? c->name : std::string("plugin")) + ": " + (message ? message : "");
  switch (level) {
    case FACELAB_LOG_DEBUG: log::debug(line); break;
    case FACELAB_LOG_INFO: log::info(line); break;
    case FACELAB_LOG_WARNING: log::warning(line); break;
    default: log::error(line); break;
  }
}

void set_error(void*, const char* message) { error_text = message ? message : ""; }

int find_data_file(void*, const char* relative, char* path, uint32_t capacity) {
  if (!relative || !path) return FACELAB_BAD_ARGUMENT;
  const auto found = facelab::find_data_file(relative);
  if (!found) {
    error_text = std::string("no data file ") + relative + " ($FACELAB_DATA_PATH, <exe>/../share/facelab, " +
                 FACELAB_SOURCE_DATA_DIR + ")";
    return FACELAB_ERROR;
  }
  const std::string text = found->string();
  if (text.size() + 1 > capacity) return FACELAB_TRUNCATED;
  std::memcpy(path, text.c_str(), text.size() + 1);
  return static_cast<int>(text.size());
}

void clear_error() { error_text.clear(); }
std::string last_error() { return error_text; }

}  // namespace facelab::host
