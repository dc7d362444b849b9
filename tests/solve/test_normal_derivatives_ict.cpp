// The vertices' motions and their normals' derivatives along the geometric columns (kernels/normal_derivatives.cl)
// on an ICT frame: the device equals the twin, the twin agrees with central differences of the positions and of
// the normals themselves, and the comparison flags normals held fixed (the approximation the linearisation made
// before).
#include <gtest/gtest.h>

#include <cmath>

#include "facelab/normal_derivatives.h"
#include "facelab/rig_eval.h"
#include "facelab/vertex_visibility.h"
#include "frame_fixture.h"
#include "shared/linearize.h"

namespace facelab {
namespace {

class NormalDerivativesIct : public ::testing::Test {
 protected:
  void SetUp() override {
    state_ = frame_.perturbed(1.0);
    frame_.evaluate(state_);
    samples_ = frame_.device->draw_samples(frame_.camera, 4000);
    layout_.weights = layout_.identity = true;
    layout_.pose = false;
    layout_.expression_count = frame_.rig->expression_count();
    layout_.identity_modes = 50;
    table_ = ColumnTable::build(layout_, frame_.coupling, state_.weights);
  }

  std::vector<float> twin() {
    host_ = frame_.device->read();
    return frame_.device->host_normal_derivatives(host_, table_, state_.pose);
  }

  // The camera-space positions (host) at the state moved by h along geometric column `column` of the table.
  std::vector<float> positions_moved(int column, double h) const {
    test::FrameState s = state_;
    const int weights = layout_.weights_offset(), identity = layout_.identity_offset();
    if (column >= identity) s.identity[column - identity] += h;
    else s.weights[column - weights] += h;
    return evaluate_rig_twin(*frame_.rig, 50, frame_.coefficients(s), s.pose, frame_.camera).camera_positions;
  }

  // Their normals.
  std::vector<float> normals_moved(int column, double h) const {
    return compute_normals_twin(positions_moved(column, h), frame_.rig->triangles,
                                build_vertex_triangles(frame_.rig->triangles, frame_.rig->vertex_count,
                                                       opaque_triangles(*frame_.rig)));
  }

  // |derivative − central difference| / |central difference| over the listed vertices (2-norms: the normals are
  // floats of float positions, so a single vertex's difference is noisy) for a column: of the normals, or with
  // `motion` of the positions.
  double disagreement(const std::vector<float>& derivatives, int column, double h, bool motion = false) const {
    const std::vector<float> plus = motion ? positions_moved(column, h) : normals_moved(column, h);
    const std::vector<float> minus = motion ? positions_moved(column, -h) : normals_moved(column, -h);
    const int stride = fl_column_stride(table_.count());
    double error = 0, scale = 0;
    for (int v : vertices_)
      for (int c = 0; c < 3; ++c) {
        const double numeric = (double(plus[3 * v + c]) - minus[3 * v + c]) / (2 * h);
        const double analytic = derivatives[fl_column_entry(v, motion ? c : 3 + c, column, stride)];
        error += (analytic - numeric) * (analytic - numeric);
        scale += numeric * numeric;
      }
    return scale > 0 ? std::sqrt(error / scale) : 0.0;
  }

  test::RenderedFrame frame_;
  test::FrameState state_;
  SurfaceSamples samples_;
  FrameColumns layout_;
  ColumnTable table_;
  DeviceRig::HostCopies host_;
  std::vector<int> vertices_;
};

TEST_F(NormalDerivativesIct, DeviceEqualsTheTwin) {
  const std::vector<float> expected = twin();
  const DeviceFrameInputs in = frame_.device->linearization_inputs(state_.pose, frame_.camera, state_.light, table_);
  std::vector<float> device(expected.size());
  ASSERT_EQ(frame_.context.queue().enqueueReadBuffer(*in.normal_derivatives, CL_TRUE, 0,
                                                       sizeof(float) * device.size(), device.data()),
            CL_SUCCESS);
  // Every column is geometric; the rows of the samples' vertices are the defined ones.
  const std::vector<int> vertices = samples_.vertices(frame_.rig->triangles, frame_.rig->vertex_count);
  const int stride = fl_column_stride(table_.count());
  double worst = 0, largest = 0;
  for (int column = 0; column < table_.count(); ++column)
    for (int v : vertices)
      for (int c = 0; c < 6; ++c) {
        const std::size_t i = fl_column_entry(v, c, column, stride);
        worst = std::max(worst, double(std::fabs(device[i] - expected[i])));
        largest = std::max(largest, double(std::fabs(expected[i])));
      }
  std::printf("device vs twin over %d columns × %zu vertices: %.2e of the largest derivative %.3e\n",
              table_.count(), vertices.size(), worst / largest, largest);
  EXPECT_GT(largest, 0.0);
  EXPECT_LT(worst, 1e-5 * largest);
}

TEST_F(NormalDerivativesIct, TwinAgreesWithFiniteDifferencesOfTheNormals) {
  const std::vector<float> derivatives = twin();
  vertices_ = samples_.vertices(frame_.rig->triangles, frame_.rig->vertex_count);
  ASSERT_GT(vertices_.size(), 500u);
  for (const char* name : {"jawOpen", "mouthClose", "browInnerUp_L", "eyeBlink_R"}) {
    const double error = disagreement(derivatives, layout_.weights_offset() + frame_.rig->expression_index(name), 2e-2);
    std::printf("%-14s relative %.2e\n", name, error);
    EXPECT_LT(error, 1e-2) << name;  // measured 9e-4 .. 4.6e-3: float normals, noise / 2h
  }
  for (int k : {0, 7, 49}) {
    const double error = disagreement(derivatives, layout_.identity_offset() + k, 5e-2);
    std::printf("identity %-5d relative %.2e\n", k, error);
    EXPECT_LT(error, 1e-2) << "identity " << k;  // measured 1.4e-3 .. 2.8e-3
  }
}

TEST_F(NormalDerivativesIct, TwinMotionsAgreeWithFiniteDifferencesOfThePositions) {
  const std::vector<float> derivatives = twin();
  vertices_ = samples_.vertices(frame_.rig->triangles, frame_.rig->vertex_count);
  for (const char* name : {"jawOpen", "mouthClose", "browInnerUp_L"}) {
    const double error =
        disagreement(derivatives, layout_.weights_offset() + frame_.rig->expression_index(name), 2e-2, true);
    std::printf("%-14s motion relative %.2e\n", name, error);
    EXPECT_LT(error, 1e-3) << name;
  }
  const double error = disagreement(derivatives, layout_.identity_offset() + 7, 5e-2, true);
  std::printf("identity 7      motion relative %.2e\n", error);
  EXPECT_LT(error, 1e-3);
}

TEST_F(NormalDerivativesIct, NormalsHeldFixedAreFlagged) {
  vertices_ = samples_.vertices(frame_.rig->triangles, frame_.rig->vertex_count);
  const std::vector<float> held(twin().size(), 0.0f);
  const int jaw = layout_.weights_offset() + frame_.rig->expression_index("jawOpen");
  EXPECT_GT(disagreement(held, jaw, 1e-3), 0.5);
}

}  // namespace
}  // namespace facelab
