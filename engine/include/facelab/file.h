// Whole-file reads and atomic writes (temp file in the same folder + rename), so that a crash or a killed
// farm job never leaves a truncated solution, cache entry or report behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace facelab {

// Throws Error(kIo) naming the path when the file cannot be read.
std::string read_text_file(const std::filesystem::path& path);
std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path);

// Writes to "<path>.tmp.<pid>.<n>" beside the target, fsyncs, then renames over the target; creates
// missing parent folders. Throws Error(kIo) naming the path on failure and removes the temp file.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// $FACELAB_CACHE, else $XDG_CACHE_HOME/facelab, else $HOME/.cache/facelab (DESIGN.md §8). Not created here.
std::filesystem::path cache_root();

}  // namespace facelab
