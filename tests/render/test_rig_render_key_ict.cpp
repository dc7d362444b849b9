// The key light's cast shadows on the ICT head (RigRenderer with a key, docs/design.md §5): lit from the side,
// the face has pixels that face the key and are shadowed (the nose's shadow on the far cheek) beside lit ones, a
// shadowed pixel shades exactly as without the key, and a render without a key casts no rays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "facelab/compute.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/synth.h"
#include "support/test_support.h"

namespace facelab {
namespace {

// Camera space: toward image right (+x), a little up (−y) and toward the camera (−z); low enough across the face
// that the nose shadows the cheek on the image's left.
KeyLight side_key() {
  KeyLight key;
  key.direction = normalised_direction({0.85f, -0.25f, -0.45f}, "the test key");
  key.radiance = {0.8f, 0.8f, 0.8f};
  return key;
}

// The ICT neutral, frontal, rendered at 320×240 under a dim ambient light with and without the side key, once per
// process (ctest runs one test per process; by hand, the suite shares it).
class IctKeyShadows : public ::testing::Test {
 protected:
  struct Renders {
    Rig rig;
    Intrinsics camera;
    std::vector<float> key_visibility;  // of the render with the key
    std::vector<float> cosine;          // per pixel, the key's cosine at the pixel's triangle (0 where empty)
    VisibilityBuffer visibility;
    ShadedImage with_key, without_key;
    std::vector<float> pixels;          // the projected vertices
    std::vector<float> without_key_visibility;
  };

  static void SetUpTestSuite() {
    auto r = std::make_unique<Renders>();
    r->rig = load_rig(test::ict_rig_path());
    r->camera = Intrinsics::from_fov_y(30.0, 320, 240);
    compute::Context context;
    RigRenderer renderer(context, r->rig, 0, std::vector<float>(std::size_t(r->rig.vertex_count) * 3, 0.5f));
    RigCoefficients coefficients;
    coefficients.expressions.assign(r->rig.expression_count(), 0.0f);
    const Pose pose{{0, 0, 0}, framing_translation(r->rig, r->camera, 0.6)};
    const ShLight ambient = constant_light(0.2f, 0.2f, 0.2f);
    const KeyLight key = side_key();

    renderer.render(coefficients, pose, r->camera, ambient, 0.0f);
    r->without_key = renderer.shaded();
    r->without_key_visibility = renderer.key_visibility();
    renderer.render(coefficients, pose, r->camera, ambient, 0.0f, key);
    r->with_key = renderer.shaded();
    r->key_visibility = renderer.key_visibility();
    r->visibility = renderer.visibility();
    r->pixels = renderer.evaluation().pixels;

    // The triangle's own normal, turned toward the camera (the pixel shows its front), against the key.
    const std::vector<float>& x = renderer.evaluation().camera_positions;
    r->cosine.assign(r->visibility.triangle.size(), 0.0f);
    for (std::size_t p = 0; p < r->cosine.size(); ++p) {
      const int t = r->visibility.triangle[p];
      if (t < 0) continue;
      const float* a = &x[3 * r->rig.triangles[3 * t]];
      const float* b = &x[3 * r->rig.triangles[3 * t + 1]];
      const float* c = &x[3 * r->rig.triangles[3 * t + 2]];
      const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const double toward_camera = -(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]);
      const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (!(length > 0)) continue;
      const double sign = toward_camera < 0 ? -1.0 : 1.0;
      r->cosine[p] = float(sign * (n[0] * key.direction[0] + n[1] * key.direction[1] + n[2] * key.direction[2]) / length);
    }
    renders_ = std::move(r);
  }
  static void TearDownTestSuite() { renders_.reset(); }

  static std::unique_ptr<Renders> renders_;
};

std::unique_ptr<IctKeyShadows::Renders> IctKeyShadows::renders_;

// Pixels turned toward the key by at least this cosine: without a cast shadow they would be clearly lit.
constexpr float kFacing = 0.2f;

TEST_F(IctKeyShadows, SomePixelsFacingTheKeyAreShadowedAndMostAreLit) {
  const Renders& r = *renders_;
  ASSERT_EQ(r.key_visibility.size(), r.visibility.triangle.size());
  long shadowed = 0, lit = 0, covered = 0;
  for (std::size_t p = 0; p < r.key_visibility.size(); ++p) {
    if (r.visibility.triangle[p] < 0) continue;
    ++covered;
    if (r.cosine[p] < kFacing) continue;
    (r.key_visibility[p] == 0.0f ? shadowed : lit) += 1;
  }
  std::printf("%ld covered pixels, facing the key: %ld lit, %ld shadowed\n", covered, lit, shadowed);
  EXPECT_GT(shadowed, 50) << "the head should shadow some of itself";
  EXPECT_GT(lit, 10 * shadowed) << "most of what faces the key should see it";
}

// The key comes from the image's right: the nose's shadow falls on its left, beside it and not above the brows.
TEST_F(IctKeyShadows, TheNoseShadowsTheCheekOnTheSideAwayFromTheKey) {
  const Renders& r = *renders_;
  const std::vector<int>& ibug = r.rig.landmarks.at("ibug68");
  const float* nose_tip = &r.pixels[2 * ibug[30]];
  const float* nose_bridge = &r.pixels[2 * ibug[27]];
  const double face_width = r.pixels[2 * ibug[16]] - r.pixels[2 * ibug[0]];
  const PixelRegion& region = r.visibility.region;
  long beside_nose = 0;
  for (std::size_t p = 0; p < r.key_visibility.size(); ++p) {
    if (r.visibility.triangle[p] < 0 || r.cosine[p] < kFacing || r.key_visibility[p] != 0.0f) continue;
    const double x = region.x0 + long(p) % region.width() + 0.5, y = region.y0 + long(p) / region.width() + 0.5;
    if (x < nose_tip[0] && x > nose_tip[0] - 0.2 * face_width && y > nose_bridge[1] && y < nose_tip[1] + 0.1 * face_width)
      ++beside_nose;
  }
  EXPECT_GT(beside_nose, 10) << "shadowed pixels facing the key left of the nose, between its bridge and tip";
}

TEST_F(IctKeyShadows, AShadowedPixelHasTheColourOfTheRenderWithoutTheKey) {
  const Renders& r = *renders_;
  ASSERT_EQ(r.with_key.rgb.size(), r.without_key.rgb.size());
  long compared = 0;
  for (std::size_t p = 0; p < r.key_visibility.size(); ++p) {
    if (r.visibility.triangle[p] < 0 || r.key_visibility[p] != 0.0f) continue;
    ++compared;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(r.with_key.rgb[3 * p + c], r.without_key.rgb[3 * p + c]) << "pixel " << p;
  }
  EXPECT_GT(compared, 50);
}

TEST_F(IctKeyShadows, ARenderWithoutAKeyCastsNoRays) { EXPECT_TRUE(renders_->without_key_visibility.empty()); }

}  // namespace
}  // namespace facelab
