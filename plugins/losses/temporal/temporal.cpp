// temporal: second differences of the pose and the weight parameters over consecutive plate frames (DESIGN.md
// §6), r = √λ (θ_{f−1} − 2θ_f + θ_{f+1}), for every triple of consecutive frames the problem holds (frozen
// neighbours included, so a window joins the frames before and after it smoothly).
#include "../host_term.h"

namespace {

struct Temporal {
  static constexpr const char* kName = "temporal";
  static constexpr const char* kDescription = "second differences of pose and weights over consecutive frames";
  static constexpr uint32_t kBlocks = FACELAB_BLOCK_POSE | FACELAB_BLOCK_WEIGHTS;
  static constexpr const char* kConfigKeys[] = {"pose: λ of the pose's (radians and rig units) (20)",
                                                "weights: λ of the weights' (2)", nullptr};
  double pose, weights;
  explicit Temporal(const nlohmann::json& c)
      : pose(facelab::losses::number_or(c, "pose", 20)), weights(facelab::losses::number_or(c, "weights", 2)) {}

  template <typename F>
  void triples(const facelab_problem& p, uint32_t kind, F&& f) const {
    const std::vector<int32_t> frames = facelab::losses::frames_of(p, kind);
    for (std::size_t i = 1; i + 1 < frames.size(); ++i) {
      if (frames[i - 1] + 1 != frames[i] || frames[i] + 1 != frames[i + 1]) continue;
      const facelab_block* b[3] = {facelab::losses::find_block(p, kind, frames[i - 1]),
                                   facelab::losses::find_block(p, kind, frames[i]),
                                   facelab::losses::find_block(p, kind, frames[i + 1])};
      if (b[0]->column < 0 && b[1]->column < 0 && b[2]->column < 0) continue;
      f(b);
    }
  }

  int count(const facelab_problem& p) const {
    int n = 0;
    triples(p, FACELAB_BLOCK_POSE, [&](const facelab_block**) { n += 6; });
    triples(p, FACELAB_BLOCK_WEIGHTS, [&](const facelab_block** b) { n += b[0]->size; });
    return n;
  }

  void evaluate(const facelab_problem& p, facelab::losses::Rows& rows) const {
    auto second_difference = [&](const facelab_block** b, double lambda) {
      const double s = std::sqrt(lambda);
      const double c[3] = {s, -2 * s, s};
      for (uint32_t k = 0; k < b[0]->size; ++k) {
        double r = 0;
        double* row = rows.row();
        for (int i = 0; i < 3; ++i) {
          r += c[i] * b[i]->values[k];
          if (row && b[i]->column >= 0) row[b[i]->column + k] += c[i];
        }
        rows.put(r);
      }
    };
    triples(p, FACELAB_BLOCK_POSE, [&](const facelab_block** b) { second_difference(b, pose); });
    triples(p, FACELAB_BLOCK_WEIGHTS, [&](const facelab_block** b) { second_difference(b, weights); });
  }
};

}  // namespace

FACELAB_HOST_LOSS_PLUGIN(Temporal)
