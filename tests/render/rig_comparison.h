// Comparing two rig evaluations (kernel vs twin) with the tolerances the render tests hold them to.
#pragma once

#include <algorithm>
#include <cmath>
#include <ostream>
#include <vector>

#include "facelab/rig_eval.h"

namespace facelab::test {

constexpr double kPositionTolerance = 1e-4;  // rig units (cm)
constexpr double kPixelTolerance = 1e-3;     // pixels

inline double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(double(a[i]) - double(b[i])));
  return worst;
}

struct EvaluationDiff {
  double rig = 0, camera = 0, pixels = 0;
  bool within_tolerance() const {
    return rig <= kPositionTolerance && camera <= kPositionTolerance && pixels <= kPixelTolerance;
  }
};

inline std::ostream& operator<<(std::ostream& out, const EvaluationDiff& d) {
  return out << "max |diff|: rig " << d.rig << ", camera " << d.camera << ", pixels " << d.pixels;
}

inline EvaluationDiff compare(const RigEvaluation& a, const RigEvaluation& b) {
  return {max_abs_diff(a.rig_positions, b.rig_positions), max_abs_diff(a.camera_positions, b.camera_positions),
          max_abs_diff(a.pixels, b.pixels)};
}

}  // namespace facelab::test
