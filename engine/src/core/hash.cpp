#include "facelab/hash.h"

namespace facelab {

Hasher& Hasher::bytes(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = state_;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  state_ = h;
  return *this;
}

Hasher& Hasher::text(std::string_view s) {
  const std::uint64_t n = s.size();
  value(n);
  return bytes(s.data(), s.size());
}

std::string Hasher::hex() const { return to_hex(state_); }

std::string to_hex(std::uint64_t value) {
  static const char* digits = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, value >>= 4) out[i] = digits[value & 0xf];
  return out;
}

}  // namespace facelab
