#include "facelab/log.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "facelab/error.h"

namespace facelab::log {
namespace {

Level initial_level() {
  const char* env = std::getenv("FACELAB_LOG_LEVEL");
  if (!env || !*env) return Level::kInfo;
  try {
    return parse_level(env);
  } catch (const Error&) {
    std::fprintf(stderr, "facelab: FACELAB_LOG_LEVEL=%s is not a level; using info\n", env);
    return Level::kInfo;
  }
}

std::atomic<Level>& current() {
  static std::atomic<Level> level{initial_level()};
  return level;
}

const auto kStart = std::chrono::steady_clock::now();

const char* tag(Level level) {
  switch (level) {
    case Level::kDebug: return "debug";
    case Level::kInfo: return "info";
    case Level::kWarning: return "warning";
    case Level::kError: return "error";
    case Level::kOff: break;
  }
  return "";
}

}  // namespace

void set_level(Level level) { current().store(level); }
Level level() { return current().load(); }

Level parse_level(const std::string& text) {
  if (text == "debug") return Level::kDebug;
  if (text == "info") return Level::kInfo;
  if (text == "warning" || text == "warn") return Level::kWarning;
  if (text == "error") return Level::kError;
  if (text == "off") return Level::kOff;
  throw Error(ErrorKind::kUsage, "unknown log level '" + text + "' (debug, info, warning, error, off)");
}

void write(Level level, const std::string& message) {
  // One fprintf per line under a lock: parallel actors' lines never interleave mid-line.
  static std::mutex mutex;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - kStart).count();
  std::lock_guard<std::mutex> lock(mutex);
  std::fprintf(stderr, "[%8.3f %-7s] %s\n", seconds, tag(level), message.c_str());
  std::fflush(stderr);
}

}  // namespace facelab::log
