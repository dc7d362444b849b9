// sparsity: L1 on the expression weights (DESIGN.md §6) as r_j = √(λ_j / (w_j + ε)) · w_j with w ≥ 0, so that
// ½r² = ½λ w²/(w + ε) ≈ ½λw away from 0: few shapes explain an expression, as an animator would key it. The
// residual is that function itself, differentiated exactly (the gradient check holds), so the reweighting
// follows the weights at every linearisation. mouthClose's parameter is s (mouthClose = s·jawOpen): its
// residual uses the weight s·jawOpen.
#include "../host_term.h"

namespace {

struct Sparsity {
  static constexpr const char* kName = "sparsity";
  static constexpr const char* kDescription = "L1 on the expression weights, as a reweighted square";
  static constexpr uint32_t kBlocks = FACELAB_BLOCK_WEIGHTS;
  static constexpr const char* kConfigKeys[] = {"weight: λ per unit weight (0.02)",
                                                "epsilon: ε, the weight below which the penalty turns quadratic (0.02)",
                                                nullptr};
  double epsilon;
  explicit Sparsity(const nlohmann::json& c) : epsilon(facelab::losses::number_or(c, "epsilon", 0.02)) {
    if (!(epsilon > 0)) throw std::invalid_argument("'epsilon' must be positive");
  }

  int count(const facelab_problem& p) const {
    int n = 0;
    for (uint32_t i = 0; i < p.block_count; ++i)
      if (p.blocks[i].kind == FACELAB_BLOCK_WEIGHTS && p.blocks[i].column >= 0) n += p.blocks[i].size;
    return n;
  }

  void evaluate(const facelab_problem& p, facelab::losses::Rows& rows) const {
    for (uint32_t b = 0; b < p.block_count; ++b) {
      const facelab_block& block = p.blocks[b];
      if (block.kind != FACELAB_BLOCK_WEIGHTS || block.column < 0) continue;
      for (uint32_t j = 0; j < block.size; ++j) {
        const int jaw = p.mouth_close_of ? p.mouth_close_of[j] : -1;
        // w = θ_j, or s·θ_jaw for mouthClose.
        const double w = jaw >= 0 ? block.values[j] * block.values[jaw] : block.values[j];
        const double wc = std::max(w, 0.0);
        const double q = wc + epsilon;
        // r = w/√q, dr/dw = (w + 2ε)/(2 q^{3/2})
        const double dr = (wc + 2 * epsilon) / (2 * q * std::sqrt(q));
        if (double* row = rows.row()) {
          if (jaw >= 0) {
            row[block.column + j] = dr * block.values[jaw];
            row[block.column + jaw] = dr * block.values[j];
          } else {
            row[block.column + j] = dr;
          }
        }
        rows.put(wc / std::sqrt(q));
      }
    }
  }
};

}  // namespace

FACELAB_HOST_LOSS_PLUGIN(Sparsity)
