// SHA-256 (FIPS 180-4): the identity of the model files a landmark plugin runs, as facelab.landmarks/1's
// producer.model_sha256 records it. Plugin-side code shared by the built-in plugins, so that none of them
// needs a crypto library (plugins depend on the ABI headers, not on the engine).
#pragma once

#include <cstddef>
#include <string>

namespace facelab::plugin_support {

// 64 lowercase hex digits of the SHA-256 of `size` bytes at `data`.
std::string sha256_hex(const void* data, std::size_t size);

// The same of a whole file; empty when the file cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace facelab::plugin_support
