// The host services behind facelab_host_api (plugin/abi.h): logging with the plugin's name, the per-thread
// error text of the plugin call in progress, and data file lookup.
#pragma once

#include <cstdint>
#include <string>

namespace facelab::host {

// What facelab_host_api::host points at: one per plugin library.
struct Context {
  std::string name;  // the library's name without "facelab_": the log prefix
};

void log(void* context, int level, const char* message);
void set_error(void* context, const char* message);
int find_data_file(void* context, const char* relative, char* path, uint32_t capacity);

// "error", "truncated", ... for a facelab_status a plugin call returned: what the host's errors say.
const char* status_text(int status);

// The text set on this thread since the last clear_error().
void clear_error();
std::string last_error();

}  // namespace facelab::host
