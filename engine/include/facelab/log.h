// Levelled logging to stderr (one line per message, with elapsed time and level), shared by the engine,
// the tools and (through the host API) plugins. FACELAB_LOG_LEVEL=debug|info|warning|error sets the level.
#pragma once

#include <sstream>
#include <string>

namespace facelab::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

void set_level(Level level);
Level level();
// Parses "debug", "info", "warning"/"warn", "error", "off"; throws Error(kUsage) otherwise.
Level parse_level(const std::string& text);

void write(Level level, const std::string& message);

namespace detail {
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace detail

// The arguments are streamed only when the level is enabled.
template <typename... Args>
void debug(const Args&... args) {
  if (level() <= Level::kDebug) write(Level::kDebug, detail::concat(args...));
}
template <typename... Args>
void info(const Args&... args) {
  if (level() <= Level::kInfo) write(Level::kInfo, detail::concat(args...));
}
template <typename... Args>
void warning(const Args&... args) {
  if (level() <= Level::kWarning) write(Level::kWarning, detail::concat(args...));
}
template <typename... Args>
void error(const Args&... args) {
  if (level() <= Level::kError) write(Level::kError, detail::concat(args...));
}

}  // namespace facelab::log
