// SHA-256 (FIPS 180-4) of a file: the identity of the models an instance runs, as facelab.landmarks/1's
// producer.model_sha256 records it. Own code, so that the plugin needs no crypto library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace facelab::mediapipe478 {

// 64 lowercase hex digits of the SHA-256 of `size` bytes at `data`.
std::string sha256_hex(const void* data, std::size_t size);

}  // namespace facelab::mediapipe478
