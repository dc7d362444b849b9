// The Levenberg–Marquardt step of the solve (DESIGN.md §6): the box's projected active set, the free columns'
// normal equations scaled to a unit diagonal, and the damped step clamped into the box.
#pragma once

#include <vector>

namespace facelab {

// The columns not held at a bound: a column at its lower bound (within 1e-12) whose gradient is positive, or at
// its upper bound with a negative gradient, would leave the box along the descent direction, so it stays put.
std::vector<int> free_columns(const std::vector<double>& x, const std::vector<double>& lo,
                              const std::vector<double>& hi, const std::vector<double>& gradient);

// The normal equations (H, g) of the free columns scaled by D = diag(H)^½: D⁻¹HD⁻¹ and D⁻¹g, so that the
// damping μ is relative to each column's own curvature. A column without curvature gets the scale 1e-6.
struct ScaledNormalEquations {
  std::vector<int> columns;      // the free columns, in the order of the rows below
  std::vector<double> hessian;   // n×n, symmetric, unit diagonal where the column has curvature
  std::vector<double> gradient;  // n
  std::vector<double> scale;     // n: D

  // `hessian`: the symmetric columns×columns matrix (either storage order), `gradient` its columns entries.
  static ScaledNormalEquations of(const double* hessian, int columns, const double* gradient,
                                  std::vector<int> free);

  // x with every free column moved by D⁻¹y, (D⁻¹HD⁻¹ + μI) y = −D⁻¹g solved by LDLT in double, and clamped
  // into [lo, hi].
  std::vector<double> step(const std::vector<double>& x, double mu, const std::vector<double>& lo,
                           const std::vector<double>& hi) const;

  // The decrease −(gᵀδ + ½ δᵀHδ) that the quadratic model predicts for the move from x to `moved`: beside the
  // cost's actual decrease it says how well the linearisation describes the cost there.
  double model_decrease(const std::vector<double>& x, const std::vector<double>& moved) const;
};

}  // namespace facelab
