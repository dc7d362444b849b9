// The device linearisation of a loss term on an ICT frame (kernels/linearize.cl): JᵀWJ and JᵀWr equal the
// twin's, are bit-identical across runs, and the gradient agrees with finite differences of the cost per block,
// while a term with a deliberately wrong derivative is flagged. The state has a key light from the upper side, so
// that some samples lie in its cast shadows and every check covers the key's columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "facelab/gradient_check.h"
#include "facelab/loss_term.h"
#include "facelab/plugin/loss_sample.h"
#include "frame_fixture.h"
#include "support/test_support.h"

namespace facelab {
namespace {

FrameColumns all_columns(const Rig& rig) {
  FrameColumns c;
  c.pose = c.weights = c.light = c.key = c.identity = c.specular = true;
  c.expression_count = rig.expression_count();
  c.identity_modes = 50;
  return c;
}

class LinearizeIct : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = frame_.perturbed(1.0);
    state_.key.direction = normalised_direction({0.7f, -0.45f, -0.55f}, "the test's key");
    state_.key.radiance = {0.5f, 0.45f, 0.4f};
    frame_.evaluate(state_);
    samples_ = frame_.device->draw_samples(frame_.camera, 4000);
    frame_.device->set_key_visibility(samples_, state_.key.direction);
    window_ = frame_.window();
    ASSERT_GT(samples_.count(), 1500);
    const auto shadowed = std::count(samples_.key_visibility.begin(), samples_.key_visibility.end(), 0.0f);
    ASSERT_GT(shadowed, samples_.count() / 50) << "the key casts no shadow on the samples";
  }

  NormalEquations linearize(DeviceTermKernel& kernel, const FrameColumns& layout) {
    kernel.set_samples(samples_, frame_.rig->triangles, frame_.rig->vertex_count);
    kernel.set_plate(window_);
    const ColumnTable table = ColumnTable::build(layout, frame_.coupling, state_.weights);
    DeviceFrameInputs in = frame_.device->linearization_inputs(state_.pose, frame_.camera, state_.light, table);
    in.key = state_.key;
    return kernel.linearize(in, table);
  }

  NormalEquations device(const LossTerm& term, const FrameColumns& layout, ReductionTile tile = {}) {
    DeviceTermKernel kernel(frame_.context, term, tile);
    return linearize(kernel, layout);
  }

  NormalEquations twin(const LossTerm& term, const FrameColumns& layout) {
    const DeviceRig::HostCopies host = frame_.device->read();
    TwinFrameInputs in;
    in.camera_positions = &host.camera_positions;
    in.normals = &host.normals;
    in.albedo = &frame_.albedo;
    in.triangles = &frame_.rig->triangles;
    const ColumnTable table = ColumnTable::build(layout, frame_.coupling, state_.weights);
    const std::vector<float> normal_derivatives = frame_.device->host_normal_derivatives(host, table, state_.pose);
    in.normal_derivatives = &normal_derivatives;
    in.vertex_count = frame_.rig->vertex_count;
    in.pose = state_.pose;
    in.camera = frame_.camera;
    in.light = state_.light;
    in.key = state_.key;
    in.specular = frame_.specular;
    return linearize_twin(term, samples_, window_, in, table);
  }

  FrameParameters parameters() const {
    return {state_.pose, state_.weights, state_.identity, state_.light, state_.key, frame_.specular};
  }

  test::RenderedFrame frame_{320, 240, 1.0f};  // with skin's specular lobe, so that every check covers it
  test::FrameState state_;
  SurfaceSamples samples_;
  PlateWindow window_;
  PluginHost host_{{FACELAB_TEST_PLUGIN_DIR, FACELAB_TEST_LOSSES "/wrong"}};
};

TEST_F(LinearizeIct, DeviceNormalEquationsEqualTheTwinsOnAnIctFrame) {
  const LossTerm term(host_, "photometric");
  const FrameColumns layout = all_columns(*frame_.rig);
  const NormalEquations d = device(term, layout), t = twin(term, layout);
  ASSERT_EQ(d.columns, 6 + 53 + 27 + 5 + 50 + 1);
  EXPECT_EQ(d.residuals, t.residuals);
  EXPECT_NEAR(d.cost, t.cost, 1e-4 * t.cost);
  double worst_h = 0, worst_g = 0;
  const int n = d.columns;
  for (int i = 0; i < n; ++i) {
    const double gi = std::sqrt(t.hessian[i * n + i] * t.cost);  // the scale of column i's gradient
    worst_g = std::max(worst_g, std::fabs(d.gradient[i] - t.gradient[i]) / gi);
    for (int j = 0; j < n; ++j) {
      const double scale = std::sqrt(t.hessian[i * n + i] * t.hessian[j * n + j]);
      worst_h = std::max(worst_h, std::fabs(d.hessian[i * n + j] - t.hessian[i * n + j]) / scale);
    }
  }
  std::printf("device vs twin, %d samples: JᵀWJ %.2e, JᵀWr %.2e (relative to the diagonal)\n", samples_.count(),
              worst_h, worst_g);
  EXPECT_LT(worst_h, 1e-4);
  EXPECT_LT(worst_g, 1e-4);
}

TEST_F(LinearizeIct, DeviceNormalEquationsAreBitIdenticalAcrossRuns) {
  const LossTerm term(host_, "photometric");
  const FrameColumns layout = all_columns(*frame_.rig);
  const NormalEquations a = device(term, layout), b = device(term, layout);
  EXPECT_EQ(a.hessian, b.hessian);
  EXPECT_EQ(a.gradient, b.gradient);
  EXPECT_EQ(a.cost, b.cost);
}

// A CPU's float8 tiles and a GPU's one-column tiles sum every entry in the same order.
TEST_F(LinearizeIct, DeviceNormalEquationsAreTheSameBitsForEveryReductionTile) {
  const LossTerm term(host_, "photometric");
  const FrameColumns layout = all_columns(*frame_.rig);
  const NormalEquations reference = device(term, layout, {1, 1});
  for (const ReductionTile tile : {ReductionTile{4, 1}, ReductionTile{8, 4}, ReductionTile{3, 8}, ReductionTile{}}) {
    const NormalEquations other = device(term, layout, tile);
    EXPECT_EQ(other.hessian, reference.hessian) << tile.rows << "x" << tile.width;
    EXPECT_EQ(other.gradient, reference.gradient) << tile.rows << "x" << tile.width;
    EXPECT_EQ(other.cost, reference.cost) << tile.rows << "x" << tile.width;
  }
}

TEST_F(LinearizeIct, ATileOfAnotherWidthIsRefused) {
  const LossTerm term(host_, "photometric");
  const Error e = test::capture_error([&] { DeviceTermKernel kernel(frame_.context, term, {4, 16}); });
  EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  EXPECT_NE(e.message().find("4x16"), std::string::npos) << e.message();
}

// bench/solve times the reduction alone on rows of constants (kernels/linearize.cl, FL_PARTS 2): every chunk of
// every work-group passes all its rows through the sums, as in the solve.
TEST_F(LinearizeIct, TheReductionPartAloneSumsEveryChunksRows) {
  const LossTerm term(host_, "photometric");
  const FrameColumns layout = all_columns(*frame_.rig);
  DeviceTermKernel kernel(frame_.context, term, {}, KernelParts::kReduction);
  const NormalEquations e = linearize(kernel, layout);
  const int n = e.columns, chunk = kernel.samples_per_chunk(), group = kernel.samples_per_group();
  long chunks = 0;
  for (int first = 0; first < samples_.count(); first += group)
    chunks += (std::min(group, samples_.count() - first) + chunk - 1) / chunk;
  // Row r, column c of a chunk holds 1 / (1 + (r (n + 1) + c) mod 7); column n is the residual's.
  auto value = [n](int r, int c) { return 1.0 / (1 + (r * (n + 1) + c) % 7); };
  auto expected = [&](int i, int j) {
    double sum = 0;
    for (int r = 0; r < chunk * FACELAB_SAMPLE_MAX_RESIDUALS; ++r) sum += value(r, i) * value(r, j);
    return double(chunks) * sum;
  };
  for (auto [i, j] : {std::pair{0, 0}, {0, n - 1}, {17, 40}, {n - 1, n - 1}})
    EXPECT_NEAR(e.hessian[std::size_t(i) * n + j], expected(i, j), 1e-5 * expected(i, j)) << i << "," << j;
  for (int i : {0, n / 2, n - 1}) EXPECT_NEAR(e.gradient[i], expected(i, n), 1e-5 * expected(i, n)) << i;
  EXPECT_EQ(e.cost, 0.0);
  EXPECT_EQ(e.residuals, 0);
}

TEST_F(LinearizeIct, CostKernelEqualsTheLinearisationsCost) {
  const LossTerm term(host_, "photometric", json::Value::parse(R"({"robust": {"kind": "huber", "scale": 0.05}})"));
  DeviceTermKernel kernel(frame_.context, term);
  kernel.set_samples(samples_, frame_.rig->triangles, frame_.rig->vertex_count);
  kernel.set_plate(window_);
  FrameColumns layout;
  layout.expression_count = frame_.rig->expression_count();
  const ColumnTable table = ColumnTable::build(layout, frame_.coupling, state_.weights);
  DeviceFrameInputs in = frame_.device->linearization_inputs(state_.pose, frame_.camera, state_.light, table);
  in.key = state_.key;
  const NormalEquations full = kernel.linearize(in, table);
  const NormalEquations cost = kernel.cost(in);
  EXPECT_EQ(cost.residuals, full.residuals);
  EXPECT_NEAR(cost.cost, full.cost, 1e-5 * full.cost);
}

TEST_F(LinearizeIct, TheKernelWeighsItsSamplesByTheTermsWeightAtTheLevelItIsGiven) {
  const LossTerm term(host_, "photometric", json::Value::parse(R"({"weight": 1.0, "level_weights": [1.0, 0.25]})"));
  DeviceTermKernel kernel(frame_.context, term);
  FrameColumns layout;
  layout.expression_count = frame_.rig->expression_count();
  kernel.set_weight_scale(2.0, 0);
  const NormalEquations full = linearize(kernel, layout);
  kernel.set_weight_scale(2.0, 1);
  const NormalEquations quarter = linearize(kernel, layout);
  ASSERT_GT(full.cost, 0);
  EXPECT_NEAR(quarter.cost, 0.25 * full.cost, 1e-5 * full.cost);
  EXPECT_NEAR(quarter.gradient[0], 0.25 * full.gradient[0], 1e-5 * std::abs(full.gradient[0]) + 1e-12);
}

TEST_F(LinearizeIct, GradientAgreesWithFiniteDifferencesInEveryBlock) {
  const LossTerm term(host_, "photometric", json::Value::parse(R"({"robust": {"kind": "huber", "scale": 0.1}})"));
  for (const BlockGradientCheck& c :
       check_device_term_gradient(term, *frame_.rig, 50, samples_, window_, frame_.albedo, parameters(),
                                  all_columns(*frame_.rig), frame_.camera)) {
    std::printf("%s %-16s analytic %+.6e numeric %+.6e relative %.2e\n", c.term.c_str(), c.block.c_str(), c.analytic,
                c.numeric, c.relative_error);
    EXPECT_LT(c.relative_error, 1e-3) << c.block;
  }
}

TEST_F(LinearizeIct, GradientCheckFlagsATermWithAWrongDerivative) {
  const LossTerm wrong(host_, "test_wrong");
  int flagged = 0;
  for (const BlockGradientCheck& c :
       check_device_term_gradient(wrong, *frame_.rig, 50, samples_, window_, frame_.albedo, parameters(),
                                  all_columns(*frame_.rig), frame_.camera)) {
    std::printf("%s %-16s relative %.2e\n", c.term.c_str(), c.block.c_str(), c.relative_error);
    if (c.relative_error > 1e-2) ++flagged;
    if (c.block == "light") EXPECT_LT(c.relative_error, 1e-3);  // its light derivative is right
    else EXPECT_GT(c.relative_error, 1e-2) << c.block;
  }
  EXPECT_EQ(flagged, 4);
}

}  // namespace
}  // namespace facelab
