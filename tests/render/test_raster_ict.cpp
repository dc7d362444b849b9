// The rasteriser on the ICT head (no identity modes), posed by RigEvaluator at 1920×1080 with the face
// about 40% of the frame height: the kernel against its twin for the face region and the full head, at
// frontal, turned, tilted and 60° profile poses, plus a negative control.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/visibility_buffer.h"
#include "raster_comparison.h"
#include "support/test_support.h"

namespace facelab {
namespace {

using test::compare;
using test::device_copy;

const Rig& ict_rig() {
  static const Rig rig = [] {
    RigLoadOptions options;
    options.identity_modes = 0;
    return load_rig(test::ict_rig_path(), options);
  }();
  return rig;
}

Intrinsics hd_camera() { return Intrinsics::from_fov_y(30.0, 1920, 1080); }

// The face region's triangles: those of its OBJ faces.
std::vector<std::int32_t> face_triangles(const Rig& rig) {
  const RigRegion& face = rig.region("face");
  std::vector<std::int32_t> ids;
  for (int t = rig.first_triangle[face.first_face]; t < rig.first_triangle[face.last_face + 1]; ++t) ids.push_back(t);
  return ids;
}

std::vector<std::int32_t> all_triangles(const Rig& rig) {
  std::vector<std::int32_t> ids(rig.triangle_count());
  for (int t = 0; t < rig.triangle_count(); ++t) ids[t] = t;
  return ids;
}

std::vector<int> face_vertices(const Rig& rig) {
  const RigRegion& face = rig.region("face");
  std::vector<int> ids;
  for (int v = face.first_vertex; v <= face.last_vertex; ++v) ids.push_back(v);
  return ids;
}

// The head at the distance where the neutral face region spans 40% of the frame height.
Pose posed(double yaw_deg, double pitch_deg) {
  const Rig& rig = ict_rig();
  float low = INFINITY, high = -INFINITY;
  for (int v : face_vertices(rig)) {
    low = std::min(low, rig.neutral[3 * v + 1]);
    high = std::max(high, rig.neutral[3 * v + 1]);
  }
  const Intrinsics k = hd_camera();
  Pose pose;
  pose.rotation = {pitch_deg * M_PI / 180.0, yaw_deg * M_PI / 180.0, 0.0};
  pose.translation = {0.0, 0.0, (high - low) * k.fy / (0.4 * k.height)};
  return pose;
}

RigCoefficients expression() {
  const Rig& rig = ict_rig();
  RigCoefficients c;
  c.expressions.assign(rig.expression_count(), 0.0f);
  c.expressions[rig.expression_index("jawOpen")] = 0.4f;
  c.expressions[rig.expression_index("mouthSmile_L")] = 0.7f;
  c.expressions[rig.expression_index("eyeBlink_R")] = 1.0f;
  return c;
}

struct Rendered {
  VisibilityBuffer device, twin;
};

Rendered render(const Pose& pose, const std::vector<std::int32_t>& ids, const std::vector<int>& roi_vertices) {
  const Rig& rig = ict_rig();
  compute::Context context;
  RigEvaluator evaluator(context, rig, 0);
  evaluator.evaluate(expression(), pose, hd_camera());
  const RigEvaluation evaluation = evaluator.read();
  const PixelRegion region = bounding_region(evaluation.pixels, roi_vertices, 1920, 1080);
  Rasteriser rasteriser(context);
  rasteriser.rasterise(evaluator.camera_positions(), device_copy(context, rig.triangles), device_copy(context, ids),
                       static_cast<int>(ids.size()), hd_camera(), region);
  return {rasteriser.read(), rasterise_twin(evaluation.camera_positions, rig.triangles, ids, hd_camera(), region)};
}

struct View {
  const char* name;
  double yaw_deg, pitch_deg;
};

void PrintTo(const View& view, std::ostream* out) { *out << view.name; }

class IctRaster : public ::testing::TestWithParam<View> {};

TEST_P(IctRaster, FaceRegionMatchesTheTwin) {
  const Rig& rig = ict_rig();
  const Rendered r = render(posed(GetParam().yaw_deg, GetParam().pitch_deg), face_triangles(rig), face_vertices(rig));
  const auto diff = compare(r.device, r.twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  EXPECT_GT(diff.covered, diff.pixels / 3) << diff;
}

TEST_P(IctRaster, FullHeadMatchesTheTwin) {
  const Rig& rig = ict_rig();
  std::vector<int> every_vertex(rig.vertex_count);
  for (int v = 0; v < rig.vertex_count; ++v) every_vertex[v] = v;
  const Rendered r = render(posed(GetParam().yaw_deg, GetParam().pitch_deg), all_triangles(rig), every_vertex);
  const auto diff = compare(r.device, r.twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  EXPECT_GT(diff.covered, diff.pixels / 4) << diff;
}

INSTANTIATE_TEST_SUITE_P(Poses, IctRaster,
                         ::testing::Values(View{"frontal", 0, 0}, View{"turned", 25, -10}, View{"tilted", -15, 20},
                                           View{"profile", 60, 0}),
                         [](const ::testing::TestParamInfo<View>& info) { return std::string(info.param.name); });

// Negative control: the same head a twentieth of a degree further round is caught by the comparison.
TEST(IctRasterComparison, CatchesATwentiethOfADegree) {
  const Rig& rig = ict_rig();
  const Rendered r = render(posed(30, 0), face_triangles(rig), face_vertices(rig));
  const RigEvaluation turned = evaluate_rig_twin(rig, 0, expression(), posed(30.05, 0), hd_camera());
  const VisibilityBuffer twin =
      rasterise_twin(turned.camera_positions, rig.triangles, face_triangles(rig), hd_camera(), r.device.region);
  EXPECT_FALSE(compare(r.device, twin).within_tolerance());
}

}  // namespace
}  // namespace facelab
