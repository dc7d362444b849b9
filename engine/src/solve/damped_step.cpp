#include "facelab/damped_step.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

namespace facelab {

std::vector<int> free_columns(const std::vector<double>& x, const std::vector<double>& lo,
                              const std::vector<double>& hi, const std::vector<double>& gradient) {
  std::vector<int> free;
  for (std::size_t c = 0; c < x.size(); ++c) {
    const bool at_lo = x[c] <= lo[c] + 1e-12 && gradient[c] > 0;
    const bool at_hi = x[c] >= hi[c] - 1e-12 && gradient[c] < 0;
    if (!at_lo && !at_hi) free.push_back(static_cast<int>(c));
  }
  return free;
}

ScaledNormalEquations ScaledNormalEquations::of(const double* hessian, int columns, const double* gradient,
                                                std::vector<int> free) {
  ScaledNormalEquations s;
  s.columns = std::move(free);
  const std::size_t n = s.columns.size();
  auto h = [&](int i, int j) { return hessian[std::size_t(i) * columns + j]; };
  // Every scale first: each entry of the scaled matrix needs the scales of both its row and its column.
  s.scale.resize(n);
  for (std::size_t i = 0; i < n; ++i) s.scale[i] = std::sqrt(std::max(h(s.columns[i], s.columns[i]), 1e-12));
  s.gradient.resize(n);
  s.hessian.resize(n * n);
  for (std::size_t i = 0; i < n; ++i) {
    s.gradient[i] = gradient[s.columns[i]] / s.scale[i];
    for (std::size_t j = 0; j < n; ++j) s.hessian[i * n + j] = h(s.columns[i], s.columns[j]) / (s.scale[i] * s.scale[j]);
  }
  return s;
}

std::vector<double> ScaledNormalEquations::step(const std::vector<double>& x, double mu,
                                                const std::vector<double>& lo, const std::vector<double>& hi) const {
  const int n = static_cast<int>(columns.size());
  std::vector<double> out = x;
  if (n == 0) return out;
  Eigen::MatrixXd damped = Eigen::Map<const Eigen::MatrixXd>(hessian.data(), n, n);
  damped.diagonal().array() += mu;
  const Eigen::VectorXd y = damped.ldlt().solve(-Eigen::Map<const Eigen::VectorXd>(gradient.data(), n));
  for (int i = 0; i < n; ++i) {
    const int c = columns[i];
    out[c] = std::clamp(x[c] + y[i] / scale[i], lo[c], hi[c]);
  }
  return out;
}

double ScaledNormalEquations::model_decrease(const std::vector<double>& x, const std::vector<double>& moved) const {
  const std::size_t n = columns.size();
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = (moved[columns[i]] - x[columns[i]]) * scale[i];
  double linear = 0, quadratic = 0;
  for (std::size_t i = 0; i < n; ++i) {
    linear += gradient[i] * y[i];
    for (std::size_t j = 0; j < n; ++j) quadratic += y[i] * hessian[i * n + j] * y[j];
  }
  return -(linear + 0.5 * quadratic);
}

}  // namespace facelab
