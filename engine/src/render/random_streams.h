// Reproducible random streams for synthetic data (performances, albedo, light, noise): one independent
// generator per (seed, stream), so that changing how one part draws its numbers leaves the others as they were.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>

namespace facelab {

inline std::mt19937_64 random_stream(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
  return std::mt19937_64(sequence);
}

// A named stream: the name is hashed (FNV-1a over a basis mixed with the seed) into the stream number.
inline std::mt19937_64 random_stream(std::uint64_t seed, const std::string& name) {
  std::uint64_t h = 0xcbf29ce484222325ull ^ seed;
  for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return random_stream(h, seed);
}

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// 0 below 0, 1 above 1, C¹ in between: the shape of every synthetic ramp.
inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace facelab
