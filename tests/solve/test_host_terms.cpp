// The host loss terms (sparsity, priors, temporal) through the plugin ABI: on a random three-frame problem their
// Jacobian rows agree with central finite differences of their residuals, and a deliberately wrong Jacobian is
// caught by the same comparison.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "facelab/loss_term.h"
#include "facelab/plugin/loss.h"

namespace facelab {
namespace {

constexpr int kExpressions = 53, kModes = 50;

// Three consecutive frames (pose + weights free), the shared light and identity free, random values; the
// mouthClose coupling on expressions 2 (s) and 1 (jaw).
struct RandomProblem {
  explicit RandomProblem(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0), signed_unit(-1.0, 1.0);
    int column = 0;
    for (int f = 0; f < 3; ++f) {
      values.push_back({});
      for (int k = 0; k < 6; ++k) values.back().push_back(0.2 * signed_unit(rng) + (k == 5 ? 60 : 0));
      add(FACELAB_BLOCK_POSE, 10 + f, column), column += 6;
      values.push_back({});
      for (int j = 0; j < kExpressions; ++j) values.back().push_back(0.05 + 0.9 * unit(rng));
      add(FACELAB_BLOCK_WEIGHTS, 10 + f, column), column += kExpressions;
    }
    values.push_back({});
    for (int k = 0; k < 27; ++k) values.back().push_back(signed_unit(rng));
    add(FACELAB_BLOCK_LIGHT, -1, column), column += 27;
    values.push_back({});
    for (int k = 0; k < kModes; ++k) values.back().push_back(signed_unit(rng));
    add(FACELAB_BLOCK_IDENTITY, -1, column), column += kModes;
    columns = column;
    coupling.assign(kExpressions, -1);
    coupling[2] = 1;
    refresh();
  }
  void add(uint32_t kind, int frame, int column) {
    blocks.push_back({kind, frame, static_cast<uint32_t>(values.back().size()), column, nullptr});
  }
  void refresh() {
    for (std::size_t i = 0; i < blocks.size(); ++i) blocks[i].values = values[i].data();
    view = facelab_problem{};
    view.struct_size = sizeof(facelab_problem);
    view.column_count = columns;
    view.block_count = static_cast<uint32_t>(blocks.size());
    view.blocks = blocks.data();
    view.expression_count = kExpressions;
    view.mouth_close_of = coupling.data();
    view.identity_modes = kModes;
    view.identity_stddev = 1.0;
  }
  double& at(int column) {
    for (std::size_t i = 0; i < blocks.size(); ++i)
      if (column >= blocks[i].column && column < blocks[i].column + int(blocks[i].size))
        return values[i][column - blocks[i].column];
    throw std::out_of_range("column");
  }
  std::vector<std::vector<double>> values;
  std::vector<facelab_block> blocks;
  std::vector<int32_t> coupling;
  facelab_problem view{};
  int columns = 0;
};

// max |J − J_fd| / max |J| over all entries; `corrupt` scales the analytic column of the largest entry first.
double jacobian_error(const LossTerm& term, RandomProblem& p, double corrupt = 1.0) {
  const int rows = term.residual_count(p.view);
  std::vector<double> r(rows), j(std::size_t(rows) * p.columns, 0.0);
  term.evaluate(p.view, r.data(), j.data());
  if (corrupt != 1.0) {
    const auto largest = std::max_element(j.begin(), j.end(), [](double a, double b) { return std::fabs(a) < std::fabs(b); });
    const int column = static_cast<int>((largest - j.begin()) % p.columns);
    for (int i = 0; i < rows; ++i) j[std::size_t(i) * p.columns + column] *= corrupt;
  }
  double worst = 0, scale = 0;
  for (double v : j) scale = std::max(scale, std::fabs(v));
  const double h = 1e-6;
  for (int c = 0; c < p.columns; ++c) {
    const double saved = p.at(c);
    std::vector<double> plus(rows), minus(rows);
    p.at(c) = saved + h;
    term.evaluate(p.view, plus.data(), nullptr);
    p.at(c) = saved - h;
    term.evaluate(p.view, minus.data(), nullptr);
    p.at(c) = saved;
    for (int i = 0; i < rows; ++i)
      worst = std::max(worst, std::fabs((plus[i] - minus[i]) / (2 * h) - j[std::size_t(i) * p.columns + c]));
  }
  return scale > 0 ? worst / scale : worst;
}

class HostTerms : public ::testing::TestWithParam<const char*> {
 protected:
  PluginHost host_{{FACELAB_TEST_PLUGIN_DIR}};
};

TEST_P(HostTerms, JacobianAgreesWithFiniteDifferencesOfTheResiduals) {
  const LossTerm term(host_, GetParam());
  for (unsigned seed : {1u, 2u, 3u}) {
    RandomProblem p(seed);
    ASSERT_GT(term.residual_count(p.view), 0);
    const double error = jacobian_error(term, p);
    std::printf("%s seed %u: %.2e\n", GetParam(), seed, error);
    EXPECT_LT(error, 1e-6);
  }
}

TEST_P(HostTerms, AWrongJacobianColumnIsCaught) {
  const LossTerm term(host_, GetParam());
  RandomProblem p(4);
  EXPECT_GT(jacobian_error(term, p, 1.5), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, HostTerms, ::testing::Values("sparsity", "priors", "temporal"));

}  // namespace
}  // namespace facelab
