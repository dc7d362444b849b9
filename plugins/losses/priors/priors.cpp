// priors: the identity prior ½‖α‖²/σ² (σ the rig's weight_stddev), and for the light a weak ridge on the bands
// above 0 and, per frame, a pull toward the actor's shared light (a per-frame light follows changes in the
// plate, not the noise). The albedo's smoothness and symmetry priors act in the solve's albedo update, which
// the ABI keeps off the dense blocks (DESIGN.md §6: albedo gets its gradient only).
#include "../host_term.h"

namespace {

struct Priors {
  static constexpr const char* kName = "priors";
  static constexpr const char* kDescription = "identity prior, light ridge and per-frame light change";
  static constexpr uint32_t kBlocks = FACELAB_BLOCK_IDENTITY | FACELAB_BLOCK_LIGHT;
  static constexpr const char* kConfigKeys[] = {
      "identity: λ of ½‖α‖²/σ² (0.05)", "light: λ of the ridge on the SH bands 1 and 2 (0.01)",
      "light_change: λ of a per-frame light's distance to the shared light (0.5)", nullptr};
  double identity, light, light_change;
  explicit Priors(const nlohmann::json& c)
      : identity(facelab::losses::number_or(c, "identity", 0.05)),
        light(facelab::losses::number_or(c, "light", 0.01)),
        light_change(facelab::losses::number_or(c, "light_change", 0.5)) {}

  int count(const facelab_problem& p) const {
    int n = 0;
    for (uint32_t i = 0; i < p.block_count; ++i) {
      const facelab_block& b = p.blocks[i];
      if (b.column < 0) continue;
      if (b.kind == FACELAB_BLOCK_IDENTITY) n += b.size;
      if (b.kind == FACELAB_BLOCK_LIGHT) n += 24 + (b.frame >= 0 ? 27 : 0);
    }
    return n;
  }

  void evaluate(const facelab_problem& p, facelab::losses::Rows& rows) const {
    const facelab_block* shared = facelab::losses::find_block(p, FACELAB_BLOCK_LIGHT, -1);
    for (uint32_t i = 0; i < p.block_count; ++i) {
      const facelab_block& b = p.blocks[i];
      if (b.column < 0) continue;
      if (b.kind == FACELAB_BLOCK_IDENTITY) {
        const double s = std::sqrt(identity) / (p.identity_stddev > 0 ? p.identity_stddev : 1.0);
        for (uint32_t k = 0; k < b.size; ++k) {
          if (double* row = rows.row()) row[b.column + k] = s;
          rows.put(s * b.values[k]);
        }
      }
      if (b.kind == FACELAB_BLOCK_LIGHT) {
        const double s = std::sqrt(light);
        for (uint32_t k = 3; k < 27; ++k) {
          if (double* row = rows.row()) row[b.column + k] = s;
          rows.put(s * b.values[k]);
        }
        if (b.frame >= 0) {
          const double c = std::sqrt(light_change);
          for (uint32_t k = 0; k < 27; ++k) {
            const double target = shared ? shared->values[k] : b.values[k];
            if (double* row = rows.row()) row[b.column + k] = c;
            rows.put(c * (b.values[k] - target));
          }
        }
      }
    }
  }
};

}  // namespace

FACELAB_HOST_LOSS_PLUGIN(Priors)
