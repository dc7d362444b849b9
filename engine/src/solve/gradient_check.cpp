#include "facelab/gradient_check.h"

#include <algorithm>
#include <cmath>

#include "facelab/device_rig.h"
#include "facelab/normal_derivatives.h"
#include "facelab/normals.h"
#include "facelab/rig_eval.h"
#include "facelab/vertex_visibility.h"

namespace facelab {
namespace {

struct TwinState {
  std::vector<float> positions, normals;
};

class TwinCost {
 public:
  TwinCost(const LossTerm& term, const Rig& rig, int identity_modes, const SurfaceSamples& samples,
           const PlateWindow& plate, const std::vector<float>& albedo, const Intrinsics& camera)
      : term_(term), rig_(rig), modes_(identity_modes), samples_(samples), plate_(plate), albedo_(albedo),
        camera_(camera), coupling_(WeightCoupling::of(rig.expression_names)) {
    deltas_ = vertex_major_deltas(rig, identity_modes);
    adjacency_ = build_vertex_triangles(rig.triangles, rig.vertex_count, opaque_triangles(rig));
    sample_vertices_ = samples.vertices(rig.triangles, rig.vertex_count);
  }

  RigCoefficients coefficients(const FrameParameters& p) const {
    RigCoefficients c;
    const std::vector<double> w = coupling_.weights(p.weights);
    c.expressions.assign(w.begin(), w.end());
    c.identity.assign(p.identity.begin(), p.identity.end());
    return c;
  }

  TwinFrameInputs inputs(const FrameParameters& p, TwinState& state) const {
    state.positions = evaluate_rig_twin(rig_, modes_, coefficients(p), p.pose, camera_).camera_positions;
    state.normals = compute_normals_twin(state.positions, rig_.triangles, adjacency_);
    TwinFrameInputs in;
    in.camera_positions = &state.positions;
    in.normals = &state.normals;
    in.albedo = &albedo_;
    in.triangles = &rig_.triangles;
    in.pose = p.pose;
    in.camera = camera_;
    in.light = p.light;
    in.key = p.key;
    in.specular = p.specular;
    return in;
  }

  // λΣρ(r) in double over the usable residuals.
  double cost(const FrameParameters& p) const {
    TwinState state;
    const std::vector<float> r = residuals_twin(term_, samples_, plate_, inputs(p, state));
    const RobustLoss& robust = term_.robust();
    double sum = 0;
    for (float v : r) {
      if (!std::isfinite(v)) continue;
      const double a = std::fabs(v), s = robust.scale;
      if (robust.kind == RobustLoss::Kind::kHuber && a > s)
        sum += s * (a - 0.5 * s);
      else if (robust.kind == RobustLoss::Kind::kCauchy)
        sum += 0.5 * s * s * std::log1p(double(v) * v / (s * s));
      else
        sum += 0.5 * double(v) * v;
    }
    return term_.weight(0) * sum;
  }

  NormalEquations linearize(const FrameParameters& p, const FrameColumns& layout) const {
    TwinState state;
    TwinFrameInputs in = inputs(p, state);
    const ColumnTable table = ColumnTable::build(layout, coupling_, p.weights);
    const std::vector<float> normal_derivatives = normal_derivatives_twin(
        state.positions, rig_.triangles, adjacency_, sample_vertices_, deltas_, modes_ + rig_.expression_count(), table, p.pose);
    in.normal_derivatives = &normal_derivatives;
    in.vertex_count = rig_.vertex_count;
    return linearize_twin(term_, samples_, plate_, in, table);
  }

 private:
  const LossTerm& term_;
  const Rig& rig_;
  int modes_;
  const SurfaceSamples& samples_;
  const PlateWindow& plate_;
  const std::vector<float>& albedo_;
  Intrinsics camera_;
  WeightCoupling coupling_;
  std::vector<float> deltas_;
  VertexTriangles adjacency_;
  std::vector<int> sample_vertices_;
};

}  // namespace

std::vector<BlockGradientCheck> check_device_term_gradient(const LossTerm& term, const Rig& rig, int identity_modes,
                                                           const SurfaceSamples& samples, const PlateWindow& plate,
                                                           const std::vector<float>& albedo,
                                                           const FrameParameters& at, const FrameColumns& layout,
                                                           const Intrinsics& camera) {
  const TwinCost twin(term, rig, identity_modes, samples, plate, albedo, camera);
  const NormalEquations eq = twin.linearize(at, layout);
  struct Block {
    const char* name;
    int offset, size;
    double step;  // along a unit direction: big enough for float's rounding, small for the curvature
  };
  std::vector<Block> blocks;
  if (layout.pose) {
    blocks.push_back({"pose rotation", 0, 3, 2e-4});
    blocks.push_back({"pose translation", 3, 3, 1e-3});
  }
  if (layout.weights) blocks.push_back({"weights", layout.weights_offset(), layout.expression_count, 5e-3});
  if (layout.light) blocks.push_back({"light", layout.light_offset(), 27, 2e-2});
  if (layout.key) blocks.push_back({"key light", layout.key_offset(), kKeyColumns, 2e-3});
  if (layout.identity) blocks.push_back({"identity", layout.identity_offset(), layout.identity_modes, 5e-2});
  if (layout.specular) blocks.push_back({"specular", layout.specular_offset(), 1, 2e-2});

  std::vector<BlockGradientCheck> out;
  for (const Block& b : blocks) {
    std::vector<double> direction(b.size);
    double norm = 0;
    for (int i = 0; i < b.size; ++i) {
      direction[i] = std::sin(12.9898 * (i + 1) + 78.233 * b.offset);
      norm += direction[i] * direction[i];
    }
    for (double& d : direction) d /= std::sqrt(norm);
    auto moved = [&](double h) {
      FrameParameters p = at;
      std::array<double, 2> key_steps{0, 0};
      for (int i = 0; i < b.size; ++i) {
        const int column = b.offset + i;
        const double delta = h * direction[i];
        if (layout.pose && column < 3) p.pose.rotation[column] += delta;
        else if (layout.pose && column < 6) p.pose.translation[column - 3] += delta;
        else if (column >= layout.weights_offset() && layout.weights && column < layout.weights_offset() + layout.expression_count)
          p.weights[column - layout.weights_offset()] += delta;
        else if (layout.light && column >= layout.light_offset() && column < layout.light_offset() + 27)
          p.light[(column - layout.light_offset()) / 3][(column - layout.light_offset()) % 3] += static_cast<float>(delta);
        else if (layout.key && column >= layout.key_offset() && column < layout.key_offset() + 3)
          p.key.radiance[column - layout.key_offset()] += static_cast<float>(delta);
        else if (layout.key && column >= layout.key_offset() && column < layout.key_offset() + kKeyColumns)
          key_steps[column - layout.key_offset() - 3] = delta;
        else if (layout.specular && column == layout.specular_offset())
          p.specular += static_cast<float>(delta);
        else if (layout.identity)
          p.identity[column - layout.identity_offset()] += delta;
      }
      if (key_steps[0] != 0 || key_steps[1] != 0) {
        const auto t = key_tangents(at.key.direction);
        std::array<float, 3> d;
        for (int c = 0; c < 3; ++c)
          d[c] = static_cast<float>(at.key.direction[c] + key_steps[0] * t[0][c] + key_steps[1] * t[1][c]);
        p.key.direction = normalised_direction(d, "the key light's direction");
      }
      return p;
    };
    BlockGradientCheck check;
    check.term = term.name();
    check.block = b.name;
    double gradient_norm = 0;
    for (int i = 0; i < b.size; ++i) {
      check.analytic += eq.gradient[b.offset + i] * direction[i];
      gradient_norm += eq.gradient[b.offset + i] * eq.gradient[b.offset + i];
    }
    check.gradient_norm = std::sqrt(gradient_norm);
    check.numeric = (twin.cost(moved(b.step)) - twin.cost(moved(-b.step))) / (2 * b.step);
    const double scale = std::max(check.gradient_norm, std::fabs(check.numeric));
    if (scale == 0) continue;  // the term does not depend on the block (a term without the specular lobe)
    check.relative_error = std::fabs(check.analytic - check.numeric) / scale;
    out.push_back(check);
  }
  return out;
}

}  // namespace facelab
