// Content hashes for cache keys and for the rig's topology/content identity (64-bit FNV-1a: stable across
// runs, platforms and compilers, which std::hash is not).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace facelab {

class Hasher {
 public:
  Hasher& bytes(const void* data, std::size_t size);
  Hasher& text(std::string_view s);  // length-prefixed, so ("ab","c") and ("a","bc") differ
  template <typename T>
  Hasher& value(const T& v) { return bytes(&v, sizeof(T)); }

  std::uint64_t digest() const { return state_; }
  std::string hex() const;  // 16 lowercase hex digits

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

std::string to_hex(std::uint64_t value);

}  // namespace facelab
