// landmarks: the landmark init's term in the photometric solve (DESIGN.md §6): r = √c · (model − observed) / σ
// per visible, confident point, c the detector's confidence and σ its typical error; the host places the points
// (the embedding's surface points with their yaw blend, contour slots on the outline: frozen per linearisation)
// and gives their pixel Jacobians. Iris points stay out until a gaze block exists (eyeballs are rigid in ICT).
#include <algorithm>

#include "../host_term.h"

namespace {

struct Landmarks {
  static constexpr const char* kName = "landmarks";
  static constexpr const char* kDescription = "detector landmarks against the rig's points, confidence-weighted";
  static constexpr uint32_t kBlocks = FACELAB_BLOCK_POSE | FACELAB_BLOCK_WEIGHTS | FACELAB_BLOCK_IDENTITY;
  static constexpr const char* kConfigKeys[] = {"weight: λ (0.02)", "sigma_px: the detector's typical error in px (3)",
                                                "min_confidence: points below it are not used (0.3)",
                                                "contours: use the jaw/face-oval points (true)", nullptr};
  double sigma, min_confidence;
  bool contours;
  explicit Landmarks(const nlohmann::json& c)
      : sigma(facelab::losses::number_or(c, "sigma_px", 3.0)),
        min_confidence(facelab::losses::number_or(c, "min_confidence", 0.3)),
        contours(!c.contains("contours") || c["contours"].get<bool>()) {
    if (!(sigma > 0)) throw std::invalid_argument("'sigma_px' must be positive");
  }

  static constexpr uint32_t kMaxPoints = 1024;

  std::vector<facelab_landmark_point> points(const facelab_problem& p, int32_t frame, std::vector<double>* jacobian) const {
    std::vector<facelab_landmark_point> pts(kMaxPoints);
    if (jacobian) jacobian->assign(std::size_t(2) * kMaxPoints * p.column_count, 0.0);
    const int n = p.landmarks(p.context, frame, pts.data(), jacobian ? jacobian->data() : nullptr, kMaxPoints);
    if (n < 0) throw std::runtime_error("the host could not place the landmarks of frame " + std::to_string(frame));
    pts.resize(n);
    return pts;
  }

  bool used(const facelab_landmark_point& pt) const {
    return pt.visible && pt.confidence >= min_confidence && pt.group != 2 && (contours || pt.group != 1);
  }

  int count(const facelab_problem& p) const {
    if (!p.landmarks) return 0;
    int n = 0;
    for (uint32_t i = 0; i < p.block_count; ++i) {
      const facelab_block& b = p.blocks[i];
      if (b.kind != FACELAB_BLOCK_POSE || b.column < 0) continue;
      for (const auto& pt : points(p, b.frame, nullptr)) n += used(pt) ? 2 : 0;
    }
    return n;
  }

  void evaluate(const facelab_problem& p, facelab::losses::Rows& rows) const {
    if (!p.landmarks) return;
    std::vector<double> jacobian;
    for (uint32_t i = 0; i < p.block_count; ++i) {
      const facelab_block& b = p.blocks[i];
      if (b.kind != FACELAB_BLOCK_POSE || b.column < 0) continue;
      const auto pts = points(p, b.frame, rows.jacobian ? &jacobian : nullptr);
      for (std::size_t k = 0; k < pts.size(); ++k) {
        if (!used(pts[k])) continue;
        const double s = std::sqrt(pts[k].confidence) / sigma;
        for (int axis = 0; axis < 2; ++axis) {
          if (double* row = rows.row()) {
            const double* source = jacobian.data() + (2 * k + axis) * p.column_count;
            for (uint32_t c = 0; c < p.column_count; ++c) row[c] = s * source[c];
          }
          rows.put(s * (pts[k].model[axis] - pts[k].observed[axis]));
        }
      }
    }
  }
};

}  // namespace

FACELAB_HOST_LOSS_PLUGIN(Landmarks)
