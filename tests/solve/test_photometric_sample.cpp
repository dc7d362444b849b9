// The photometric term's per-sample function (plugins/losses/photometric/photometric_sample.h), diffuse with the key
// light plus the white Fresnel-weighted specular lobe: its derivatives along the sample's position, normal, light,
// key light and the actor's specular scale agree with finite differences of its residuals, the Lambertian or
// key-less derivatives fail the same comparison on a specular, key-lit sample, an actor's scale of 0 is the
// Lambertian model, and a sample in the key's shadow shades as without the key.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "facelab/loss_term.h"
#include "facelab/plugin/loss_sample.h"
#include "shared/linearize.h"

namespace facelab {
namespace {

// A sample state: the camera-space point, its (unit) normal, albedo and light. The plate is one flat colour, so
// that its interpolant has no gradient and the residual's motion along x is the shading's alone.
struct State {
  std::array<float, 3> x, n, albedo;
  std::array<float, FACELAB_SAMPLE_LIGHT> light;
  float specular = 1.0f;  // the actor's scale of the lobe
  std::array<float, 3> key_direction{0.0f, 0.0f, -1.0f}, key_radiance{0.0f, 0.0f, 0.0f};
  float key_visibility = 1.0f;
};

facelab_sample setup(const State& state) {
  // A triangle whose three corners are the sample: fl_sample_setup interpolates, normalises and fills the rest.
  const std::vector<float> positions = {state.x[0], state.x[1], state.x[2], state.x[0], state.x[1], state.x[2],
                                        state.x[0], state.x[1], state.x[2]};
  const std::vector<float> normals = {state.n[0], state.n[1], state.n[2], state.n[0], state.n[1], state.n[2],
                                      state.n[0], state.n[1], state.n[2]};
  const std::vector<float> albedo = {state.albedo[0], state.albedo[1], state.albedo[2], state.albedo[0],
                                     state.albedo[1], state.albedo[2], state.albedo[0], state.albedo[1],
                                     state.albedo[2]};
  const std::vector<float> plate(3 * 16 * 16, 0.4f);
  const int window[4] = {0, 0, 16, 16};
  const int vertices[3] = {0, 1, 2};
  float frame[FL_FRAME_FLOATS] = {};
  const float camera[6] = {500.0f, 500.0f, 8.0f, 8.0f, 0.0f, 0.0f};
  for (int i = 0; i < 6; ++i) frame[FL_FRAME_CAMERA + i] = camera[i];
  frame[FL_FRAME_SPECULAR] = state.specular;
  for (int c = 0; c < 3; ++c) {
    frame[FL_FRAME_KEY + c] = state.key_direction[c];
    frame[FL_FRAME_KEY + 3 + c] = state.key_radiance[c];
  }
  facelab_sample s;
  EXPECT_TRUE(fl_sample_setup(positions.data(), normals.data(), albedo.data(), vertices, 0.3f, 0.3f,
                              state.key_visibility, frame, plate.data(), window, state.light.data(), &s));
  return s;
}

State random_state(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  State s;
  s.x = {3.0f * u(rng), 3.0f * u(rng), 60.0f + 5.0f * u(rng)};
  // A normal that faces the camera at an angle between about 20° and 80°: the Fresnel weight's useful range.
  const float d = std::sqrt(s.x[0] * s.x[0] + s.x[1] * s.x[1] + s.x[2] * s.x[2]);
  const std::array<float, 3> v = {-s.x[0] / d, -s.x[1] / d, -s.x[2] / d};
  std::array<float, 3> n;
  float nv = 0.0f;
  do {
    for (int c = 0; c < 3; ++c) n[c] = v[c] + 1.2f * u(rng);
    const float length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; ++c) n[c] /= length;
    nv = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
  } while (nv < 0.2f || nv > 0.95f);
  s.n = n;
  s.albedo = {0.6f + 0.2f * u(rng), 0.4f + 0.1f * u(rng), 0.3f + 0.1f * u(rng)};
  for (int i = 0; i < FACELAB_SAMPLE_LIGHT; ++i) s.light[i] = (i < 3 ? 2.5f : 0.6f) + 0.4f * u(rng);
  // A key the sample faces at n·d between 0.2 and 0.9, clear of the terminator's kink, drawn from a stream of its
  // own so that the other quantities are the draws they were before the key.
  std::mt19937 key_rng(static_cast<unsigned>(1e4f * s.x[2]));
  float nd = 0.0f;
  do {
    for (int c = 0; c < 3; ++c) s.key_direction[c] = n[c] + 1.5f * u(key_rng);
    const float length = std::sqrt(s.key_direction[0] * s.key_direction[0] + s.key_direction[1] * s.key_direction[1] +
                                   s.key_direction[2] * s.key_direction[2]);
    for (float& c : s.key_direction) c /= length;
    nd = n[0] * s.key_direction[0] + n[1] * s.key_direction[1] + n[2] * s.key_direction[2];
  } while (nd < 0.2f || nd > 0.9f);
  s.key_radiance = {1.2f + 0.3f * u(key_rng), 1.1f + 0.3f * u(key_rng), 1.0f + 0.3f * u(key_rng)};
  return s;
}

std::array<float, 3> residuals(const LossTerm& term, const State& state) {
  const facelab_sample s = setup(state);
  facelab_sample_derivatives d;
  std::array<float, FACELAB_SAMPLE_MAX_RESIDUALS> r{};
  EXPECT_EQ(term.sample(s, term.parameters().data(), r.data(), d), 3);
  return {r[0], r[1], r[2]};
}

// The largest relative disagreement, over the three residuals, between `analytic` (∂r_c along a direction) and
// the central difference of `move(state, ±h)`, with a floor of 1e-4 under the scale: float residuals of about
// 0.1 give differences of that order along the position, where the lobe changes slowly.
template <typename Move>
double disagreement(const LossTerm& term, const State& state, float h, const std::array<double, 3>& analytic,
                    Move move) {
  State plus = state, minus = state;
  move(plus, h);
  move(minus, -h);
  const auto rp = residuals(term, plus), rm = residuals(term, minus);
  double worst = 0.0, scale = 0.0;
  for (int c = 0; c < 3; ++c) scale = std::max(scale, std::abs(analytic[c]));
  for (int c = 0; c < 3; ++c) {
    const double numeric = (double(rp[c]) - double(rm[c])) / (2.0 * h);
    worst = std::max(worst, std::abs(numeric - analytic[c]) / (scale + 1e-4));
  }
  return worst;
}

struct Check {
  double position = 0, normal = 0, light = 0, specular = 0, key_radiance = 0, key_direction = 0;
};

// Residuals at the actor's scale `specular` and a lit key, derivatives taken at `derivative_specular` and
// `derivative_key_visibility`: the worst disagreement per quantity over random states. The normal moves along the
// tangent plane (the engine chains d_n through the normalisation), the key's direction freely (the engine chains
// d_key_direction along its tangents).
Check check(const LossTerm& residual, float specular, float derivative_specular, float derivative_key_visibility) {
  std::mt19937 rng(7);
  Check worst;
  for (int trial = 0; trial < 40; ++trial) {
    State state = random_state(rng);
    state.specular = derivative_specular;
    state.key_visibility = derivative_key_visibility;
    const facelab_sample s = setup(state);
    state.specular = specular;
    state.key_visibility = 1.0f;
    facelab_sample_derivatives d;
    float r[FACELAB_SAMPLE_MAX_RESIDUALS];
    residual.sample(s, residual.parameters().data(), r, d);
    for (int j = 0; j < 3; ++j) {
      const std::array<double, 3> dx = {d.d_x[0][j], d.d_x[1][j], d.d_x[2][j]};
      worst.position = std::max(worst.position, disagreement(residual, state, 0.5f, dx, [j](State& st, float h) {
        st.x[j] += h;
      }));
    }
    for (int axis = 0; axis < 2; ++axis) {
      // A tangent of the sphere at n.
      const std::array<float, 3> a = axis == 0 ? std::array<float, 3>{1, 0, 0} : std::array<float, 3>{0, 1, 0};
      const float an = a[0] * s.n[0] + a[1] * s.n[1] + a[2] * s.n[2];
      const std::array<float, 3> t = {a[0] - an * s.n[0], a[1] - an * s.n[1], a[2] - an * s.n[2]};
      std::array<double, 3> dn{};
      for (int c = 0; c < 3; ++c) dn[c] = d.d_n[c][0] * t[0] + d.d_n[c][1] * t[1] + d.d_n[c][2] * t[2];
      worst.normal = std::max(worst.normal, disagreement(residual, state, 2e-3f, dn, [&](State& st, float h) {
        for (int c = 0; c < 3; ++c) st.n[c] = s.n[c] + h * t[c];
      }));
    }
    const std::array<double, 3> ds = {d.d_specular[0], d.d_specular[1], d.d_specular[2]};
    worst.specular = std::max(worst.specular, disagreement(residual, state, 0.05f, ds, [](State& st, float h) {
      st.specular += h;
    }));
    for (int j = 0; j < 3; ++j) {
      const std::array<double, 3> dk = {d.d_key_radiance[0][j], d.d_key_radiance[1][j], d.d_key_radiance[2][j]};
      worst.key_radiance = std::max(worst.key_radiance, disagreement(residual, state, 0.05f, dk, [j](State& st, float h) {
        st.key_radiance[j] += h;
      }));
      const std::array<double, 3> dd = {d.d_key_direction[0][j], d.d_key_direction[1][j], d.d_key_direction[2][j]};
      // The lit shading is linear in d, so a step as long as the radiance's keeps float rounding out of it.
      worst.key_direction = std::max(worst.key_direction, disagreement(residual, state, 0.05f, dd, [j](State& st, float h) {
        st.key_direction[j] += h;
      }));
    }
    for (int i : {0, 4, 9, 14, 20, 26}) {
      const std::array<double, 3> dl = {d.d_light[0][i], d.d_light[1][i], d.d_light[2][i]};
      worst.light = std::max(worst.light, disagreement(residual, state, 0.05f, dl, [i](State& st, float h) {
        st.light[i] += h;
      }));
    }
  }
  return worst;
}

class PhotometricSample : public ::testing::Test {
 protected:
  const PluginHost host_{{FACELAB_TEST_PLUGIN_DIR}};
};

TEST_F(PhotometricSample, DerivativesAgreeWithFiniteDifferencesAlongPositionNormalLightAndKey) {
  const LossTerm term(host_, "photometric");
  const Check c = check(term, 1.0f, 1.0f, 1.0f);
  std::printf("worst relative disagreement: position %.2e normal %.2e light %.2e specular %.2e key radiance %.2e "
              "key direction %.2e\n", c.position, c.normal, c.light, c.specular, c.key_radiance, c.key_direction);
  EXPECT_LT(c.position, 1e-3);
  EXPECT_LT(c.normal, 1e-3);
  EXPECT_LT(c.light, 1e-3);
  EXPECT_LT(c.specular, 1e-3);
  EXPECT_LT(c.key_radiance, 1e-3);
  EXPECT_LT(c.key_direction, 1e-3);
}

TEST_F(PhotometricSample, TheLambertianDerivativesOfASpecularSampleAreFlagged) {
  const LossTerm term(host_, "photometric");
  const Check c = check(term, 1.0f, 0.0f, 1.0f);
  EXPECT_GT(c.position, 1e-2);
  EXPECT_GT(c.normal, 1e-2);
  EXPECT_GT(c.light, 1e-2);
}

TEST_F(PhotometricSample, TheShadowedDerivativesOfAKeyLitSampleAreFlagged) {
  const LossTerm term(host_, "photometric");
  const Check c = check(term, 1.0f, 1.0f, 0.0f);
  EXPECT_GT(c.normal, 1e-2);
  EXPECT_GT(c.key_radiance, 1e-2);
  EXPECT_GT(c.key_direction, 1e-2);
}

TEST_F(PhotometricSample, ASampleInTheKeysShadowShadesAsWithoutTheKey) {
  const LossTerm term(host_, "photometric");
  std::mt19937 rng(5);
  State lit = random_state(rng);
  State shadowed = lit, keyless = lit;
  shadowed.key_visibility = 0.0f;
  keyless.key_radiance = {0.0f, 0.0f, 0.0f};
  const auto rs = residuals(term, shadowed), rn = residuals(term, keyless), rl = residuals(term, lit);
  const facelab_sample s = setup(lit);
  const float nd = s.n[0] * s.key_direction[0] + s.n[1] * s.key_direction[1] + s.n[2] * s.key_direction[2];
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(rs[c], rn[c]);
    EXPECT_NEAR(rn[c] - rl[c], s.albedo[c] * s.key_radiance[c] * nd, 1e-5f);  // lit: a·K·(n·d) more light
  }
}

TEST_F(PhotometricSample, ZeroSpecularIsTheLambertianModel) {
  const LossTerm term(host_, "photometric");
  std::mt19937 rng(3);
  State state = random_state(rng);
  state.specular = 0.0f;
  state.key_radiance = {0.0f, 0.0f, 0.0f};
  const facelab_sample s = setup(state);
  const auto r = residuals(term, state);
  for (int c = 0; c < 3; ++c) {
    float irradiance = 0.0f;
    for (int k = 0; k < 9; ++k) irradiance += s.light[3 * k + c] * s.sh[k];
    EXPECT_FLOAT_EQ(r[c], s.plate[c] - s.albedo[c] * irradiance);
  }
}

TEST_F(PhotometricSample, TheLobeAddsTheLightsRadianceAlongTheMirroredViewTimesFresnel) {
  // Facing the camera: r = v, n·v = 1, so the lobe is F₀ times the radiance the light sends toward the camera.
  const LossTerm term(host_, "photometric");
  State state;
  state.x = {0.0f, 0.0f, 60.0f};
  state.n = {0.0f, 0.0f, -1.0f};
  state.albedo = {0.5f, 0.5f, 0.5f};
  state.light.fill(0.0f);
  for (int c = 0; c < 3; ++c) state.light[3 * 2 + c] = -1.0f;  // Y_{1,0} = c₁·z: light from the camera's side
  State lambertian = state;
  lambertian.specular = 0.0f;
  const auto diffuse = residuals(term, lambertian), full = residuals(term, state);
  const float radiance = 1.5f * 0.488603f;  // (π/Â₁) · c₁ · (−z) along r = (0, 0, −1)
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(diffuse[c] - full[c], 0.04f * radiance, 1e-6f);
}

}  // namespace
}  // namespace facelab
