// The gradient check of DESIGN.md §6: a loss term's analytic gradient JᵀWr per parameter block against central
// finite differences of its cost, during a real solve or in a test, naming the term and block that disagree.
#pragma once

#include <string>
#include <vector>

#include "facelab/linearize.h"
#include "facelab/rig.h"

namespace facelab {

// One frame's parameters as the solve holds them.
struct FrameParameters {
  Pose pose;
  std::vector<double> weights;   // weight parameters (WeightCoupling: mouthClose as s)
  std::vector<double> identity;  // the actor's, identity_modes long
  ShLight light{};
  KeyLight key;                  // off: no key light
  float specular = 1.0f;         // the actor's specular scale
};

struct BlockGradientCheck {
  std::string term, block;  // "photometric", "pose rotation" / "pose translation" / "weights" / "light" / "identity" /
                            // "key light" / "specular"
  double analytic = 0;      // g · d along a fixed pseudo-random unit direction d in the block
  double numeric = 0;       // (C(θ + h d) − C(θ − h d)) / 2h
  double gradient_norm = 0;   // |g| over the block
  // |analytic − numeric| / max(|g|, |numeric|): relative to the block's whole gradient, since a direction's
  // derivative can cancel to near 0 while every component is large.
  double relative_error = 0;
};

// For a device term at frozen samples, through the twin (the rig and its vertex normals evaluated on the host at
// every moved state: the full model, normals included, as the Jacobian differentiates it). The cost is λΣρ(r) with the
// term's robust loss, whose gradient is the IRLS-weighted JᵀWr. Blocks the layout leaves out are skipped, and so are
// those the term's cost does not depend on (gradient and difference both exactly 0).
std::vector<BlockGradientCheck> check_device_term_gradient(const LossTerm& term, const Rig& rig, int identity_modes,
                                                           const SurfaceSamples& samples, const PlateWindow& plate,
                                                           const std::vector<float>& albedo,
                                                           const FrameParameters& at, const FrameColumns& layout,
                                                           const Intrinsics& camera);

}  // namespace facelab
