// The key light of the image model (docs/design.md §5): one directional light beside the SH light, with the
// cast shadows a band-limited light cannot make. A sample's visibility toward it comes from Embree
// (VertexVisibility::key_visibility) and is frozen within a linearisation, as the samples are.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "facelab/error.h"

namespace facelab {

struct KeyLight {
  // The unit camera-space vector from the surface toward the light (the camera's side is −z, up is −y).
  std::array<float, 3> direction{0.0f, 0.0f, -1.0f};
  // RGB in the SH rows' units (irradiance/π): an unshadowed surface of albedo a facing the key gains a·radiance.
  // Zero: no key.
  std::array<float, 3> radiance{0.0f, 0.0f, 0.0f};

  bool on() const { return radiance[0] != 0.0f || radiance[1] != 0.0f || radiance[2] != 0.0f; }
  // The 6 floats the kernels take (kernels/shared/shading.h FL_KEY_FLOATS): direction, then radiance.
  std::array<float, 6> packed() const {
    return {direction[0], direction[1], direction[2], radiance[0], radiance[1], radiance[2]};
  }
};

// d / |d|; Error(kValidation) naming `what` for a zero or non-finite vector.
inline std::array<float, 3> normalised_direction(const std::array<float, 3>& d, const std::string& what) {
  const double length = std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]);
  if (!(length > 0.0) || !std::isfinite(length))
    throw Error(ErrorKind::kValidation, what + " is not a direction (zero or not finite)");
  return {float(d[0] / length), float(d[1] / length), float(d[2] / length)};
}

// Two unit vectors perpendicular to the unit `direction` and to each other, a fixed function of it: the solve
// moves the direction by d ← normalise(d + α·t₁ + β·t₂), whose derivative at α = β = 0 is (t₁, t₂). t₁ is the
// camera's x axis (or y, for a direction near it) made perpendicular to d; t₂ = d × t₁.
inline std::array<std::array<float, 3>, 2> key_tangents(const std::array<float, 3>& d) {
  const std::array<double, 3> axis = std::fabs(d[0]) < 0.9f ? std::array<double, 3>{1, 0, 0} : std::array<double, 3>{0, 1, 0};
  const double along = axis[0] * d[0] + axis[1] * d[1] + axis[2] * d[2];
  std::array<double, 3> t{axis[0] - along * d[0], axis[1] - along * d[1], axis[2] - along * d[2]};
  const double length = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  for (double& c : t) c /= length;
  const std::array<double, 3> u{d[1] * t[2] - d[2] * t[1], d[2] * t[0] - d[0] * t[2], d[0] * t[1] - d[1] * t[0]};
  return {{{float(t[0]), float(t[1]), float(t[2])}, {float(u[0]), float(u[1]), float(u[2])}}};
}

}  // namespace facelab
