// SH shading (DESIGN.md §5, docs/design.md §5): the kernel against its twin on a hand-made visibility buffer, with
// and without a key light, the key's term against a·K·max(0, n·d) by hand and gone in its shadow, the
// constant environment with and without the specular lobe, the basis and its gradient against §5's formulas evaluated by hand, the irradiance/π folding
// against a numeric integral over the sphere, and the basis gradient against finite differences (with a
// negative control).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "facelab/error.h"
#include "facelab/shading.h"
#include "shared/sh.h"
#include "support/test_support.h"

namespace facelab {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwinTolerance = 1e-5;

// Five triangles over seven vertices: camera-space positions about 60 units in front of the camera, normals
// facing it (−z) at various tilts, not unit length (the shader normalises after interpolating), and a distinct
// albedo per vertex.
struct Mesh {
  std::vector<std::int32_t> triangles{0, 1, 2, 1, 3, 2, 2, 3, 4, 4, 5, 6, 0, 6, 5};
  std::vector<float> positions{0.0f,  0.0f,  60.0f,  // v0
                               2.0f,  0.5f,  61.0f,  // v1
                               0.5f,  -3.0f, 59.0f,  // v2
                               -4.0f, 1.0f,  62.0f,  // v3
                               1.0f,  2.0f,  58.0f,  // v4
                               -1.0f, 5.0f,  60.5f,  // v5
                               6.0f,  -5.0f, 63.0f}; // v6
  std::vector<float> normals{0.0f,  0.0f,  -2.0f,   // v0
                             0.5f,  0.0f,  -1.0f,   // v1
                             0.0f,  -0.7f, -0.7f,   // v2
                             -1.0f, 0.2f,  -0.3f,   // v3
                             0.3f,  0.3f,  -0.3f,   // v4
                             0.0f,  1.0f,  -0.1f,   // v5
                             0.9f,  -0.9f, -1.5f};  // v6
  std::vector<float> albedo{0.8f,  0.6f,  0.5f,     // v0
                            0.7f,  0.5f,  0.4f,     // v1
                            0.9f,  0.7f,  0.6f,     // v2
                            0.3f,  0.2f,  0.2f,     // v3
                            0.6f,  0.4f,  0.45f,    // v4
                            0.75f, 0.55f, 0.5f,     // v5
                            0.5f,  0.3f,  0.25f};   // v6
  int triangle_count() const { return static_cast<int>(triangles.size() / 3); }
};

// A 9 × 7 region away from the plate origin; about a fifth of the pixels empty, the others on random
// triangles at random barycentrics inside them.
VisibilityBuffer random_visibility(const Mesh& mesh, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> triangle(-1, mesh.triangle_count() - 1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  VisibilityBuffer v;
  v.region = {10, 20, 19, 27};
  for (long p = 0; p < v.region.pixel_count(); ++p) {
    const int t = triangle(random);
    float b1 = unit(random), b2 = unit(random);
    if (b1 + b2 > 1.0f) b1 = 1.0f - b1, b2 = 1.0f - b2;
    v.triangle.push_back(t);
    v.barycentrics.push_back(t < 0 ? 0.0f : b1);
    v.barycentrics.push_back(t < 0 ? 0.0f : b2);
    v.depth.push_back(t < 0 ? 0.0f : 50.0f);
  }
  return v;
}

ShLight random_light(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> coefficient(-0.5f, 1.0f);
  ShLight light;
  for (auto& row : light)
    for (float& value : row) value = coefficient(random);
  light[0] = {2.5f, 2.2f, 2.0f};
  return light;
}

template <typename T>
cl::Buffer upload(compute::Context& context, const std::vector<T>& values) {
  cl_int status = CL_SUCCESS;
  cl::Buffer buffer(context.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, values.size() * sizeof(T),
                    const_cast<T*>(values.data()), &status);
  compute::check(status, "uploading a test buffer");
  return buffer;
}

// No key: every pixel lit by the SH light alone.
const KeyLight kNoKey{};

ShadedImage shade_on_device(compute::Context& context, const Mesh& mesh, const VisibilityBuffer& visibility,
                            const ShLight& light, float specular, const KeyLight& key = kNoKey,
                            const std::vector<float>& key_visibility = {}) {
  Shader shader(context);
  const cl::Buffer key_buffer = key_visibility.empty() ? cl::Buffer() : upload(context, key_visibility);
  shader.shade(visibility.region, upload(context, visibility.triangle),
               upload(context, visibility.barycentrics), upload(context, mesh.triangles),
               upload(context, mesh.positions), upload(context, mesh.normals), upload(context, mesh.albedo), light,
               key, key_visibility.empty() ? nullptr : &key_buffer, specular);
  return shader.read();
}

// A warm key from the upper left of the camera's side, toward which some of the fixture's normals face and some
// do not.
KeyLight side_key() {
  KeyLight key;
  key.direction = normalised_direction({-0.5f, -0.4f, -1.0f}, "the test key");
  key.radiance = {0.9f, 0.8f, 0.6f};
  return key;
}

// Per pixel of the region 0 or 1, about half each.
std::vector<float> mixed_visibility(long pixels, unsigned seed) {
  std::mt19937 random(seed);
  std::bernoulli_distribution lit(0.5);
  std::vector<float> v(pixels);
  for (float& x : v) x = lit(random) ? 1.0f : 0.0f;
  return v;
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(double(a[i]) - double(b[i])));
  return worst;
}

TEST(Shading, KernelMatchesTheTwin) {
  compute::Context context;
  const Mesh mesh;
  for (unsigned seed : {1u, 2u, 3u})
    for (float specular : {0.0f, 1.0f, 2.5f}) {
      const VisibilityBuffer visibility = random_visibility(mesh, seed);
      const ShLight light = random_light(seed);
      const ShadedImage device = shade_on_device(context, mesh, visibility, light, specular);
      const ShadedImage twin =
          shade_twin(visibility, mesh.triangles, mesh.positions, mesh.normals, mesh.albedo, light, kNoKey, {}, specular);
      EXPECT_EQ(device.region.x0, visibility.region.x0);
      EXPECT_EQ(device.region.y1, visibility.region.y1);
      EXPECT_LE(max_abs_diff(device.rgb, twin.rgb), kTwinTolerance) << "seed " << seed << " specular " << specular;
      EXPECT_EQ(device.mask, twin.mask) << "seed " << seed;
    }
}

TEST(Shading, KernelMatchesTheTwinWithAKeyAndMixedVisibility) {
  compute::Context context;
  const Mesh mesh;
  const KeyLight key = side_key();
  for (unsigned seed : {1u, 2u}) {
    const VisibilityBuffer visibility = random_visibility(mesh, seed);
    const std::vector<float> lit = mixed_visibility(visibility.region.pixel_count(), seed);
    const ShLight light = random_light(seed);
    const ShadedImage device = shade_on_device(context, mesh, visibility, light, 1.0f, key, lit);
    const ShadedImage twin =
        shade_twin(visibility, mesh.triangles, mesh.positions, mesh.normals, mesh.albedo, light, key, lit, 1.0f);
    EXPECT_LE(max_abs_diff(device.rgb, twin.rgb), kTwinTolerance) << "seed " << seed;
    EXPECT_EQ(device.mask, twin.mask) << "seed " << seed;
  }
}

// The key's term V·K·max(0, n·d), evaluated by hand at one pixel of the fixture: n the normalised interpolated
// normal.
double key_term_by_hand(const Mesh& mesh, const VisibilityBuffer& visibility, long p, const KeyLight& key, int c) {
  const int t = visibility.triangle[p];
  const double b1 = visibility.barycentrics[2 * p], b2 = visibility.barycentrics[2 * p + 1];
  const double w[3] = {1.0 - b1 - b2, b1, b2};
  double n[3] = {0, 0, 0}, albedo = 0;
  for (int k = 0; k < 3; ++k) {
    const int v = mesh.triangles[3 * t + k];
    for (int j = 0; j < 3; ++j) n[j] += w[k] * mesh.normals[3 * v + j];
    albedo += w[k] * mesh.albedo[3 * v + c];
  }
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const double cosine = (n[0] * key.direction[0] + n[1] * key.direction[1] + n[2] * key.direction[2]) / length;
  return albedo * key.radiance[c] * std::max(0.0, cosine);
}

TEST(Shading, APixelFacingTheKeyGainsAlbedoTimesRadianceTimesCosine) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 10);
  const ShLight light = random_light(10);
  const KeyLight key = side_key();
  const std::vector<float> lit(visibility.region.pixel_count(), 1.0f);
  const ShadedImage with_key = shade_on_device(context, mesh, visibility, light, 1.0f, key, lit);
  const ShadedImage without = shade_on_device(context, mesh, visibility, light, 1.0f);
  int facing = 0;
  for (long p = 0; p < visibility.region.pixel_count(); ++p) {
    if (visibility.triangle[p] < 0) continue;
    facing += key_term_by_hand(mesh, visibility, p, key, 0) > 0.01;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(with_key.rgb[3 * p + c] - without.rgb[3 * p + c], key_term_by_hand(mesh, visibility, p, key, c), 1e-5)
          << "pixel " << p << " channel " << c;
  }
  EXPECT_GT(facing, 10) << "the fixture should have pixels facing the key";
}

TEST(Shading, APixelInTheKeysShadowShadesAsWithoutTheKey) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 11);
  const ShLight light = random_light(11);
  const std::vector<float> shadowed(visibility.region.pixel_count(), 0.0f);
  const ShadedImage in_shadow = shade_on_device(context, mesh, visibility, light, 1.0f, side_key(), shadowed);
  const ShadedImage without = shade_on_device(context, mesh, visibility, light, 1.0f);
  EXPECT_EQ(in_shadow.rgb, without.rgb);
}

// Negative control for the comparison above: one light coefficient off by 1e-3 is visible.
TEST(Shading, TwinComparisonCatchesAWrongLightCoefficient) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 4);
  const ShLight light = random_light(4);
  ShLight wrong = light;
  wrong[6][1] += 1e-3f;
  const ShadedImage device = shade_on_device(context, mesh, visibility, light, 1.0f);
  const ShadedImage twin =
      shade_twin(visibility, mesh.triangles, mesh.positions, mesh.normals, mesh.albedo, wrong, kNoKey, {}, 1.0f);
  EXPECT_GT(max_abs_diff(device.rgb, twin.rgb), kTwinTolerance);
}

TEST(Shading, EmptyPixelsAreBlackAndOutsideTheMask) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 5);
  const ShadedImage image = shade_on_device(context, mesh, visibility, random_light(5), 1.0f);
  int empty = 0;
  for (long p = 0; p < visibility.region.pixel_count(); ++p) {
    const bool covered = visibility.triangle[p] >= 0;
    empty += !covered;
    EXPECT_EQ(image.mask[p], covered ? 1.0f : 0.0f) << "pixel " << p;
    if (!covered) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(image.rgb[3 * p + c], 0.0f) << "pixel " << p;
    }
  }
  EXPECT_GT(empty, 0) << "the fixture should have empty pixels";
}

// A constant environment of radiance R lights every normal alike: c = a · R without the specular lobe, and
// c = a · R + s · F(n·v) · R with it, F Schlick's Fresnel of F₀ = 0.04 at the pixel's interpolated normal and view.
void expect_constant_environment(float specular) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 6);
  const std::array<float, 3> radiance{1.3f, 0.9f, 0.7f};
  const ShadedImage image =
      shade_on_device(context, mesh, visibility, constant_light(radiance[0], radiance[1], radiance[2]), specular);
  for (long p = 0; p < visibility.region.pixel_count(); ++p) {
    const int t = visibility.triangle[p];
    if (t < 0) continue;
    const double b1 = visibility.barycentrics[2 * p], b2 = visibility.barycentrics[2 * p + 1];
    const double w[3] = {1.0 - b1 - b2, b1, b2};
    double x[3] = {0, 0, 0}, n[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        x[c] += w[k] * mesh.positions[3 * mesh.triangles[3 * t + k] + c];
        n[c] += w[k] * mesh.normals[3 * mesh.triangles[3 * t + k] + c];
      }
    const double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    const double xl = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const double cosine = std::clamp(-(n[0] * x[0] + n[1] * x[1] + n[2] * x[2]) / (nl * xl), 0.0, 1.0);
    const double fresnel = 0.04 + 0.96 * std::pow(1.0 - cosine, 5.0);
    for (int c = 0; c < 3; ++c) {
      double albedo = 0;
      for (int k = 0; k < 3; ++k) albedo += w[k] * mesh.albedo[3 * mesh.triangles[3 * t + k] + c];
      EXPECT_NEAR(image.rgb[3 * p + c], (albedo + specular * fresnel) * radiance[c], 1e-5)
          << "pixel " << p << " channel " << c << " specular " << specular;
    }
  }
}

TEST(Shading, ConstantEnvironmentGivesAlbedoTimesRadianceWithoutTheLobe) { expect_constant_environment(0.0f); }

TEST(Shading, ConstantEnvironmentAddsFresnelTimesRadianceWithTheLobe) { expect_constant_environment(1.0f); }

// A smooth environment with content in every band (l ≤ 2, so nine coefficients hold it exactly); a
// different one per channel so that each basis function carries some channel's light.
std::array<double, 3> environment(const double* w) {
  const double x = w[0], y = w[1], z = w[2];
  return {1.0 + 0.5 * z + 0.4 * x * y + 0.2 * z * z, 0.8 + 0.3 * x - 0.2 * y * z + 0.1 * x * z,
          0.6 + 0.25 * y + 0.3 * (x * x - y * y)};
}

// ∫_{S²} f(ω) dω for an f of low polynomial degree: composite Simpson in z = cos θ (exact to degree 3,
// ~1e-10 beyond), uniform in φ (exact for the trigonometric degrees involved).
template <typename F>
void integrate_sphere(const F& f) {
  constexpr int kZ = 400, kPhi = 64;
  for (int i = 0; i <= kZ; ++i) {
    const double z = -1.0 + 2.0 * i / kZ;
    const double simpson = (i == 0 || i == kZ) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double weight = simpson * (2.0 / kZ) / 3.0 * (2.0 * kPi / kPhi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / kPhi;
      const double w[3] = {r * std::cos(phi), r * std::sin(phi), z};
      f(w, weight);
    }
  }
}

// ℓ_k = ∫ L(ω) Y_k(ω) dω with the basis of shared/sh.h.
ShLight project_environment() {
  std::array<std::array<double, 3>, 9> sum{};
  integrate_sphere([&](const double* w, double weight) {
    const float wf[3] = {float(w[0]), float(w[1]), float(w[2])};
    float y[FL_SH_COUNT];
    fl_sh_basis(wf, y);
    const std::array<double, 3> radiance = environment(w);
    for (int k = 0; k < 9; ++k)
      for (int c = 0; c < 3; ++c) sum[k][c] += weight * radiance[c] * y[k];
  });
  ShLight l;
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) l[k][c] = static_cast<float>(sum[k][c]);
  return l;
}

// (1/π) ∫ max(0, n·ω) L(ω) dω over the hemisphere around n, in a frame whose pole is n: the integrand
// is then smooth (cos θ · polynomial), so Simpson in cos θ is accurate to ~1e-10.
std::array<double, 3> irradiance_by_integration(const std::array<double, 3>& n) {
  const std::array<double, 3> helper =
      std::abs(n[0]) < 0.9 ? std::array<double, 3>{1, 0, 0} : std::array<double, 3>{0, 1, 0};
  std::array<double, 3> e1{n[1] * helper[2] - n[2] * helper[1], n[2] * helper[0] - n[0] * helper[2],
                           n[0] * helper[1] - n[1] * helper[0]};
  const double length = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& e : e1) e /= length;
  const std::array<double, 3> e2{n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2],
                                 n[0] * e1[1] - n[1] * e1[0]};
  constexpr int kU = 200, kPhi = 64;
  std::array<double, 3> sum{};
  for (int i = 0; i <= kU; ++i) {
    const double u = double(i) / kU;  // cos θ from the tangent plane to the pole
    const double simpson = (i == 0 || i == kU) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double weight = simpson * (1.0 / kU) / 3.0 * (2.0 * kPi / kPhi);
    const double s = std::sqrt(std::max(0.0, 1.0 - u * u));
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / kPhi;
      double w[3];
      for (int k = 0; k < 3; ++k) w[k] = u * n[k] + s * (std::cos(phi) * e1[k] + std::sin(phi) * e2[k]);
      const std::array<double, 3> radiance = environment(w);
      for (int c = 0; c < 3; ++c) sum[c] += weight * u * radiance[c] / kPi;
    }
  }
  return sum;
}

// Unit directions with rational coordinates, none on an axis and no two coordinates of equal magnitude, so
// that a swapped pair of basis functions, a dropped factor or a sign (Condon–Shortley) changes a value.
constexpr std::array<std::array<float, 3>, 3> kOffAxisDirections{{
    {2.0f / 7, 6.0f / 7, 3.0f / 7}, {0.6f, -0.48f, 0.64f}, {-2.0f / 7, 3.0f / 7, -6.0f / 7}}};

// DESIGN.md §5's formulas evaluated by hand at kOffAxisDirections, to 7 decimals: Y0 = 0.282095,
// Y1..Y3 = 0.488603 (y, z, x), Y4 = 1.092548 xy, Y5 = 1.092548 yz, Y6 = 0.315392 (3z² − 1),
// Y7 = 1.092548 xz, Y8 = 0.546274 (x² − y²). E.g. at (2, 6, 3)/7: Y6 = 0.315392 (27/49 − 1) = −0.1416046.
constexpr float kBasisByHand[3][FL_SH_COUNT] = {
    {0.2820950f, 0.4188026f, 0.2094013f, 0.1396009f, 0.2675628f, 0.4013442f, -0.1416046f, 0.1337814f, -0.3567504f},
    {0.2820950f, -0.2345294f, 0.3127059f, 0.2931618f, -0.3146538f, -0.3356307f, 0.0721617f, 0.4195384f, 0.0707971f},
    {0.2820950f, 0.2094013f, -0.4188026f, -0.1396009f, -0.1337814f, -0.4013442f, 0.3797577f, 0.2675628f, -0.0557422f}};

// ∂Y_k/∂x, ∂Y_k/∂y, ∂Y_k/∂z of the same polynomials at the same directions, by hand: e.g. ∂Y8/∂y = −2 · 0.546274 y,
// ∂Y6/∂z = 6 · 0.315392 z.
constexpr float kGradientByHand[3][3][FL_SH_COUNT] = {
    {{0, 0, 0, 0.4886030f, 0.9364697f, 0, 0, 0.4682349f, 0.3121566f},
     {0, 0.4886030f, 0, 0, 0.3121566f, 0.4682349f, 0, 0, -0.9364697f},
     {0, 0, 0.4886030f, 0, 0, 0.9364697f, 0.8110080f, 0.3121566f, 0}},
    {{0, 0, 0, 0.4886030f, -0.5244230f, 0, 0, 0.6992307f, 0.6555288f},
     {0, 0.4886030f, 0, 0, 0.6555288f, 0.6992307f, 0, 0, 0.5244230f},
     {0, 0, 0.4886030f, 0, 0, -0.5244230f, 1.2111053f, 0.6555288f, 0}},
    {{0, 0, 0, 0.4886030f, 0.4682349f, 0, 0, -0.9364697f, -0.3121566f},
     {0, 0.4886030f, 0, 0, -0.3121566f, -0.9364697f, 0, 0, -0.4682349f},
     {0, 0, 0.4886030f, 0, 0, 0.4682349f, -1.6220160f, -0.3121566f, 0}}};

// The 7-decimal rounding of the table and float arithmetic, with room to spare; far below any slip.
constexpr float kByHandTolerance = 2e-6f;

// What stored light coefficients mean: the order k = l² + l + m, the signs and the constants of §5.
TEST(ShBasis, EachFunctionHasDesignsFormulaAtDirectionsOffTheAxes) {
  for (int d = 0; d < 3; ++d) {
    float y[FL_SH_COUNT];
    fl_sh_basis(kOffAxisDirections[d].data(), y);
    for (int k = 0; k < FL_SH_COUNT; ++k)
      EXPECT_NEAR(y[k], kBasisByHand[d][k], kByHandTolerance) << "Y" << k << " at direction " << d;
  }
}

// The layout dy[9j + k] = ∂Y_k/∂n_j as well as the values: the solver reads it by index.
TEST(ShBasis, GradientHasTheDerivativesOfDesignsFormulaAtDirectionsOffTheAxes) {
  for (int d = 0; d < 3; ++d) {
    float dy[3 * FL_SH_COUNT];
    fl_sh_basis_gradient(kOffAxisDirections[d].data(), dy);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < FL_SH_COUNT; ++k)
        EXPECT_NEAR(dy[FL_SH_COUNT * j + k], kGradientByHand[d][j][k], kByHandTolerance)
            << "dY" << k << "/d" << "xyz"[j] << " at direction " << d;
  }
}

TEST(ShBasis, IsOrthonormalOnTheSphere) {
  std::array<std::array<double, 9>, 9> gram{};
  integrate_sphere([&](const double* w, double weight) {
    const float wf[3] = {float(w[0]), float(w[1]), float(w[2])};
    float y[FL_SH_COUNT];
    fl_sh_basis(wf, y);
    for (int a = 0; a < 9; ++a)
      for (int b = 0; b < 9; ++b) gram[a][b] += weight * y[a] * y[b];
  });
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b) EXPECT_NEAR(gram[a][b], a == b ? 1.0 : 0.0, 1e-5) << a << ", " << b;
}

// The convention of DESIGN.md §5: L holds irradiance/π, i.e. the radiance coefficients folded with
// Â_l/π, so that Σ_k L_k Y_k(n) = (1/π) ∫ max(0, n·ω) L(ω) dω.
TEST(ShBasis, FoldedLightGivesTheCosineWeightedIntegralOverPi) {
  const ShLight light = irradiance_from_radiance(project_environment());
  const std::vector<std::array<double, 3>> normals{
      {0, 0, 1},     {0, 0, -1},        {-1, 0, 0}, {0, 1, 0}, {1.0 / 3, 2.0 / 3, -2.0 / 3},
      {0.6, 0, 0.8}, {-0.48, 0.6, 0.64}};
  for (const auto& n : normals) {
    const float nf[3] = {float(n[0]), float(n[1]), float(n[2])};
    float shaded[3];
    fl_sh_irradiance(light[0].data(), nf, shaded);
    const std::array<double, 3> expected = irradiance_by_integration(n);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(shaded[c], expected[c], 1e-5)
          << "n = (" << n[0] << ", " << n[1] << ", " << n[2] << ") channel " << c;
  }
}

using BasisGradient = std::function<void(const float*, float*)>;

// Largest |analytic − central difference| of ∂Y_k/∂n_j over random points. Central differences are exact
// for the basis' quadratics, so what remains is float rounding, ~1e-5 at this step.
double gradient_error(const BasisGradient& gradient) {
  constexpr float kStep = 1e-2f;
  std::mt19937 random(7);
  std::uniform_real_distribution<float> coordinate(-1.0f, 1.0f);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const float n[3] = {coordinate(random), coordinate(random), coordinate(random)};
    float analytic[3 * FL_SH_COUNT];
    gradient(n, analytic);
    for (int j = 0; j < 3; ++j) {
      float plus[3] = {n[0], n[1], n[2]}, minus[3] = {n[0], n[1], n[2]};
      plus[j] += kStep;
      minus[j] -= kStep;
      float y_plus[FL_SH_COUNT], y_minus[FL_SH_COUNT];
      fl_sh_basis(plus, y_plus);
      fl_sh_basis(minus, y_minus);
      for (int k = 0; k < FL_SH_COUNT; ++k) {
        const double numeric = (double(y_plus[k]) - y_minus[k]) / (double(plus[j]) - minus[j]);
        worst = std::max(worst, std::abs(numeric - analytic[FL_SH_COUNT * j + k]));
      }
    }
  }
  return worst;
}

constexpr double kGradientTolerance = 1e-4;

TEST(ShBasis, GradientMatchesFiniteDifferences) {
  EXPECT_LE(gradient_error(fl_sh_basis_gradient), kGradientTolerance);
}

// Negative control: the classic slip, ∂(x² − y²)/∂x without its factor 2, fails the same check.
TEST(ShBasis, GradientCheckCatchesAWrongDerivative) {
  const BasisGradient wrong = [](const float* n, float* dy) {
    fl_sh_basis_gradient(n, dy);
    dy[8] = FL_SH_C4 * n[0];
  };
  EXPECT_GT(gradient_error(wrong), 100 * kGradientTolerance);
}

TEST(Shading, TwinRejectsATriangleIdBeyondTheList) {
  const Mesh mesh;
  VisibilityBuffer visibility = random_visibility(mesh, 8);
  visibility.triangle[3] = mesh.triangle_count();
  const Error error = test::capture_error(
      [&] { shade_twin(visibility, mesh.triangles, mesh.positions, mesh.normals, mesh.albedo, random_light(8), kNoKey, {}, 1.0f); });
  EXPECT_EQ(error.kind(), ErrorKind::kValidation);
  EXPECT_EQ(error.kernel_name(), "shade");
}

// A key without its visibility would light its own shadows: both the kernel and the twin refuse it.
TEST(Shading, AnOnKeyWithoutItsVisibilityIsAUsageError) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 12);
  const Error device = test::capture_error([&] { shade_on_device(context, mesh, visibility, random_light(12), 1.0f, side_key()); });
  EXPECT_EQ(device.kind(), ErrorKind::kUsage);
  EXPECT_EQ(device.kernel_name(), "shade");
  const Error twin = test::capture_error([&] {
    shade_twin(visibility, mesh.triangles, mesh.positions, mesh.normals, mesh.albedo, random_light(12), side_key(), {}, 1.0f);
  });
  EXPECT_EQ(twin.kind(), ErrorKind::kUsage);
}

TEST(Shading, KernelRejectsBuffersSmallerThanTheRegion) {
  compute::Context context;
  const Mesh mesh;
  const VisibilityBuffer visibility = random_visibility(mesh, 9);
  PixelRegion larger = visibility.region;
  larger.x1 += 1;
  Shader shader(context);
  const Error error = test::capture_error([&] {
    shader.shade(larger, upload(context, visibility.triangle), upload(context, visibility.barycentrics),
                 upload(context, mesh.triangles), upload(context, mesh.positions), upload(context, mesh.normals),
                 upload(context, mesh.albedo), random_light(9), kNoKey, nullptr, 1.0f);
  });
  EXPECT_EQ(error.kind(), ErrorKind::kUsage);
  EXPECT_EQ(error.kernel_name(), "shade");
}

}  // namespace
}  // namespace facelab
