// The rasteriser on meshes built here, in camera space in front of a 640×480 pinhole camera: the kernel
// against its twin on random triangle soups (shared edges, equal-depth overlaps, tiny and huge triangles,
// the near plane and the region border), and the twin's rules against their definitions (coverage area,
// no cracks or double cover, the tie rule, perspective-correct barycentrics, the near plane).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "facelab/error.h"
#include "facelab/visibility_buffer.h"
#include "raster_comparison.h"

namespace facelab {
namespace {

using test::compare;
using test::device_copy;

Intrinsics camera() {
  Intrinsics k;
  k.fx = k.fy = 500.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.width = 640;
  k.height = 480;
  return k;
}

const PixelRegion kPlate{0, 0, 640, 480};

// Camera-space triangles; vertices are added where they land on the plate at a given depth.
struct Mesh {
  std::vector<float> positions;
  std::vector<std::int32_t> triangles;

  int vertex(double u, double v, double z) {
    const Intrinsics k = camera();
    positions.push_back(static_cast<float>((u - k.cx) * z / k.fx));
    positions.push_back(static_cast<float>((v - k.cy) * z / k.fy));
    positions.push_back(static_cast<float>(z));
    return static_cast<int>(positions.size() / 3) - 1;
  }
  int triangle(int a, int b, int c) {
    triangles.insert(triangles.end(), {a, b, c});
    return static_cast<int>(triangles.size() / 3) - 1;
  }
  int triangle_at(std::array<double, 3> u, std::array<double, 3> v, std::array<double, 3> z) {
    const int a = vertex(u[0], v[0], z[0]);  // in sequence: argument evaluation order is unspecified
    const int b = vertex(u[1], v[1], z[1]);
    return triangle(a, b, vertex(u[2], v[2], z[2]));
  }
  std::vector<std::int32_t> all_ids() const {
    std::vector<std::int32_t> ids(triangles.size() / 3);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::int32_t>(i);
    return ids;
  }
};

VisibilityBuffer rasterise_on_device(const Mesh& mesh, const std::vector<std::int32_t>& ids,
                                     const PixelRegion& region, DepthTest depth_test = DepthTest::kDeviceDefault) {
  compute::Context context;
  Rasteriser rasteriser(context, depth_test);
  rasteriser.rasterise(device_copy(context, mesh.positions), device_copy(context, mesh.triangles),
                       device_copy(context, ids), static_cast<int>(ids.size()), camera(), region);
  return rasteriser.read();
}

std::int32_t triangle_at_pixel(const VisibilityBuffer& buffer, int x, int y) {
  const PixelRegion& r = buffer.region;
  return buffer.triangle[static_cast<std::size_t>(y - r.y0) * r.width() + (x - r.x0)];
}

long pixels_of(const VisibilityBuffer& buffer, std::int32_t id) {
  return std::count(buffer.triangle.begin(), buffer.triangle.end(), id);
}

// A soup with every case the rasteriser must get right; vertices at random depths in [1, 10].
Mesh random_soup(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-50.0, 690.0), v(-50.0, 530.0), z(1.0, 10.0), offset(-40.0, 40.0);
  Mesh mesh;
  for (int i = 0; i < 300; ++i) {  // ordinary triangles, some crossing the plate's and the region's border
    const double u0 = u(random), v0 = v(random);
    mesh.triangle_at({u0, u0 + offset(random), u0 + offset(random)}, {v0, v0 + offset(random), v0 + offset(random)},
                     {z(random), z(random), z(random)});
  }
  for (int i = 0; i < 100; ++i) {  // tiny: most cover no pixel centre
    const double u0 = u(random), v0 = v(random);
    mesh.triangle_at({u0, u0 + 0.7, u0 + 0.2}, {v0, v0 + 0.1, v0 + 0.8}, {z(random), z(random), z(random)});
  }
  for (int i = 0; i < 5; ++i)  // huge: far beyond the plate
    mesh.triangle_at({-3000.0 + i, 4000.0, 300.0 - i}, {-2000.0, -1500.0 + i, 5000.0},
                     {z(random), z(random), z(random)});
  for (int i = 0; i < 20; ++i) {  // equal depth: the same triangle twice, and overlaps at one constant z
    const double u0 = u(random), v0 = v(random), depth = z(random);
    const int a = mesh.vertex(u0, v0, depth), b = mesh.vertex(u0 + 30, v0 + 5, depth),
              c = mesh.vertex(u0 + 10, v0 + 25, depth);
    mesh.triangle(a, b, c);
    mesh.triangle(c, a, b);
    mesh.triangle_at({u0 + 5, u0 + 40, u0 + 15}, {v0, v0 + 10, v0 + 30}, {depth, depth, depth});
  }
  for (int i = 0; i < 20; ++i) {  // at and behind the near plane, and crossing it
    const double u0 = u(random), v0 = v(random);
    mesh.triangle_at({u0, u0 + 30, u0}, {v0, v0, v0 + 30}, {5.0, 5.0, i % 2 ? 5e-4 : -3.0});
  }
  // A jittered grid on half-pixel positions: many shared edges, many of them through pixel centres.
  std::uniform_int_distribution<int> jitter(-3, 3);
  const int n = 12;
  std::vector<int> grid;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      grid.push_back(mesh.vertex(100 + 20 * i + 0.5 * jitter(random), 150 + 20 * j + 0.5 * jitter(random),
                                 2.0 + 0.01 * (i + j)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = grid[j * (n + 1) + i], b = a + 1, c = a + n + 2, d = a + n + 1;
      mesh.triangle(a, b, c);
      mesh.triangle(a, c, d);
    }
  return mesh;
}

class RandomSoup : public ::testing::TestWithParam<unsigned> {};

TEST_P(RandomSoup, KernelMatchesTheTwinOnThePlate) {
  const Mesh mesh = random_soup(GetParam());
  const VisibilityBuffer twin = rasterise_twin(mesh.positions, mesh.triangles, mesh.all_ids(), camera(), kPlate);
  const auto diff = compare(rasterise_on_device(mesh, mesh.all_ids(), kPlate), twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  EXPECT_GT(diff.covered, diff.pixels / 2) << diff;
}

TEST_P(RandomSoup, KernelMatchesTheTwinInARegionAndASubset) {
  const Mesh mesh = random_soup(GetParam());
  std::vector<std::int32_t> subset;
  for (std::int32_t id : mesh.all_ids())
    if (id % 3 != 1) subset.push_back(id);
  const PixelRegion region{37, 61, 515, 402};
  const VisibilityBuffer twin = rasterise_twin(mesh.positions, mesh.triangles, subset, camera(), region);
  const auto diff = compare(rasterise_on_device(mesh, subset, region), twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  for (std::int32_t id : twin.triangle) EXPECT_TRUE(id < 0 || id % 3 != 1) << "triangle " << id << " was not listed";
}

TEST_P(RandomSoup, CompareExchangeDepthTestMatchesTheTwin) {
  const Mesh mesh = random_soup(GetParam());
  const VisibilityBuffer twin = rasterise_twin(mesh.positions, mesh.triangles, mesh.all_ids(), camera(), kPlate);
  const auto diff = compare(rasterise_on_device(mesh, mesh.all_ids(), kPlate, DepthTest::kCompareExchange), twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

TEST_P(RandomSoup, AtomicMinDepthTestMatchesTheTwin) {
  const Mesh mesh = random_soup(GetParam());
  const VisibilityBuffer twin = rasterise_twin(mesh.positions, mesh.triangles, mesh.all_ids(), camera(), kPlate);
  const auto diff = compare(rasterise_on_device(mesh, mesh.all_ids(), kPlate, DepthTest::kAtomicMin), twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomSoup, ::testing::Values(1u, 2u, 3u));

// Triangles spanning the plate land in every tile: far more list entries than the binning pass first
// holds, so it grows its lists and covers the frame again; the buffer is still the twin's.
Mesh plate_spanning_triangles() {
  Mesh mesh;
  for (int k = 0; k < 4; ++k)
    mesh.triangle_at({-50.0 + 7 * k, 700.0 - 11 * k, 320.0}, {-30.0, -20.0 + 5 * k, 530.0}, {3.0 + k, 5.0, 8.0 - k});
  return mesh;
}

TEST(TileBinning, TrianglesOverManyTilesMatchTheTwin) {
  const Mesh mesh = plate_spanning_triangles();
  const VisibilityBuffer twin = rasterise_twin(mesh.positions, mesh.triangles, mesh.all_ids(), camera(), kPlate);
  const auto diff = compare(rasterise_on_device(mesh, mesh.all_ids(), kPlate, DepthTest::kTileBinning), twin);
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  EXPECT_GT(diff.covered, diff.pixels / 2) << diff;
}

// Frames of different meshes and regions through one rasteriser: nothing of the first frame's tiles,
// lists or setups leaks into the second.
TEST(TileBinning, SecondFrameOnTheSameRasteriserMatchesTheTwin) {
  const Mesh first = plate_spanning_triangles(), second = random_soup(7);
  const PixelRegion region{37, 61, 515, 402};
  compute::Context context;
  Rasteriser rasteriser(context, DepthTest::kTileBinning);
  rasteriser.rasterise(device_copy(context, first.positions), device_copy(context, first.triangles),
                       device_copy(context, first.all_ids()), 4, camera(), kPlate);
  rasteriser.rasterise(device_copy(context, second.positions), device_copy(context, second.triangles),
                       device_copy(context, second.all_ids()), static_cast<int>(second.all_ids().size()), camera(),
                       region);
  const auto diff =
      compare(rasteriser.read(), rasterise_twin(second.positions, second.triangles, second.all_ids(), camera(), region));
  EXPECT_TRUE(diff.within_tolerance()) << diff;
  EXPECT_GT(diff.covered, diff.pixels / 2) << diff;
}

// Negative control: moving one vertex by a tenth of a pixel is caught by the comparison.
TEST(RasterComparison, CatchesATenthOfAPixel) {
  Mesh mesh;
  mesh.triangle_at({120, 500, 200}, {90, 160, 420}, {2.0, 9.0, 4.0});
  const VisibilityBuffer reference = rasterise_on_device(mesh, {0}, kPlate);
  mesh.positions[0] += static_cast<float>(0.1 * mesh.positions[2] / camera().fx);
  const auto diff = compare(reference, rasterise_twin(mesh.positions, mesh.triangles, {0}, camera(), kPlate));
  EXPECT_FALSE(diff.within_tolerance()) << diff;
}

// Legs of 100 and 50 px from (100.3, 100.7), the hypotenuse x + 2y = 401.7. Centres (i + ½, j + ½) inside:
// i ≥ 100, j ≥ 101 and i ≤ 400 − 2j, i.e. 301 − 2j pixels on row j = 101..150, 2500 in all: the area, as
// no centre lies within 0.2 px of an edge.
TEST(Coverage, RightTriangleCoversThePixelsWhoseCentresItHolds) {
  Mesh mesh;
  mesh.triangle_at({100.3, 200.3, 100.3}, {100.7, 100.7, 150.7}, {3.0, 4.0, 5.0});
  const VisibilityBuffer buffer = rasterise_on_device(mesh, {0}, kPlate);
  EXPECT_EQ(pixels_of(buffer, 0), 2500);
  // The corners of that count, each beside a pixel whose centre lies just outside.
  EXPECT_EQ(triangle_at_pixel(buffer, 100, 101), 0);
  EXPECT_EQ(triangle_at_pixel(buffer, 99, 101), -1);
  EXPECT_EQ(triangle_at_pixel(buffer, 100, 100), -1);
  EXPECT_EQ(triangle_at_pixel(buffer, 198, 101), 0);
  EXPECT_EQ(triangle_at_pixel(buffer, 199, 101), -1);
  EXPECT_EQ(triangle_at_pixel(buffer, 100, 150), 0);
  EXPECT_EQ(triangle_at_pixel(buffer, 101, 150), -1);
  EXPECT_EQ(triangle_at_pixel(buffer, 100, 151), -1);
}

TEST(Coverage, SquareOfTwoTrianglesCoversEveryPixelExactlyOnce) {
  // Corners on pixel centres: the outer edges and the diagonal pass through centres, so the top-left rule
  // decides: the top and left edges are in, the bottom and right edges out, the diagonal in exactly once.
  Mesh mesh;
  const int a = mesh.vertex(100.5, 100.5, 2.0), b = mesh.vertex(300.5, 100.5, 2.0),
            c = mesh.vertex(300.5, 300.5, 2.0), d = mesh.vertex(100.5, 300.5, 2.0);
  mesh.triangle(a, b, c);
  mesh.triangle(a, c, d);
  const std::vector<int> counts = coverage_counts_twin(mesh.positions, mesh.triangles, {0, 1}, camera(), kPlate);
  long wrong = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const int expected = (x >= 100 && x < 300 && y >= 100 && y < 300) ? 1 : 0;
      wrong += counts[y * 640 + x] != expected;
    }
  EXPECT_EQ(wrong, 0);
}

TEST(Coverage, JitteredGridHasNoCracksAndNoDoubleCover) {
  Mesh mesh;
  std::mt19937 random(9);
  std::uniform_int_distribution<int> jitter(-4, 4);
  const int n = 16;
  std::vector<int> grid;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool border = i == 0 || j == 0 || i == n || j == n;
      grid.push_back(mesh.vertex(80.5 + 25 * i + (border ? 0 : 0.5 * jitter(random)),
                                 40.5 + 25 * j + (border ? 0 : 0.5 * jitter(random)), 3.0));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int p = grid[j * (n + 1) + i];
      // Alternate the diagonal and the winding, as a real mesh seen from both sides would.
      if ((i + j) % 2) {
        mesh.triangle(p, p + 1, p + n + 2);
        mesh.triangle(p + n + 1, p + n + 2, p);
      } else {
        mesh.triangle(p, p + n + 1, p + 1);
        mesh.triangle(p + 1, p + n + 1, p + n + 2);
      }
    }
  const std::vector<int> counts = coverage_counts_twin(mesh.positions, mesh.triangles, mesh.all_ids(), camera(), kPlate);
  long cracks = 0, doubles = 0, outside = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const bool inside = x >= 80 && x < 480 && y >= 40 && y < 440;
      const int c = counts[y * 640 + x];
      cracks += inside && c == 0;
      doubles += c > 1;
      outside += !inside && c > 0;
    }
  EXPECT_EQ(cracks, 0);
  EXPECT_EQ(doubles, 0);
  EXPECT_EQ(outside, 0);
}

TEST(DepthOrder, NearerTriangleHidesAFartherOneListedFirst) {
  Mesh mesh;
  const int far = mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {8.0, 8.0, 8.0});
  const int near = mesh.triangle_at({120, 320, 120}, {120, 120, 320}, {4.0, 5.0, 6.0});
  const VisibilityBuffer buffer = rasterise_on_device(mesh, {far, near}, kPlate);
  EXPECT_EQ(triangle_at_pixel(buffer, 150, 150), near);
  EXPECT_EQ(triangle_at_pixel(buffer, 110, 110), far);
}

TEST(DepthOrder, CoplanarOverlapGoesToTheLowerIdEverywhere) {
  Mesh mesh;
  const int first = mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {5.0, 5.0, 5.0});
  const int second = mesh.triangle_at({150, 350, 150}, {130, 130, 330}, {5.0, 5.0, 5.0});
  const std::vector<int> overlap = coverage_counts_twin(mesh.positions, mesh.triangles, {first, second}, camera(), kPlate);
  const VisibilityBuffer buffer = rasterise_on_device(mesh, {second, first}, kPlate);
  long shared = 0, wrong = 0;
  for (std::size_t i = 0; i < overlap.size(); ++i)
    if (overlap[i] == 2) {
      ++shared;
      wrong += buffer.triangle[i] != first;
    }
  EXPECT_GT(shared, 5000);
  EXPECT_EQ(wrong, 0);
}

TEST(NearPlane, TrianglesTouchingOrCrossingItAreDropped) {
  Mesh mesh;
  mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {5.0, 5.0, 1e-3});
  mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {5.0, 5.0, -2.0});
  mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {-5.0, -5.0, -2.0});
  const VisibilityBuffer buffer = rasterise_on_device(mesh, mesh.all_ids(), kPlate);
  EXPECT_EQ(pixels_of(buffer, -1), kPlate.pixel_count());
}

TEST(NearPlane, TriangleJustInFrontOfItIsDrawn) {
  Mesh mesh;
  mesh.triangle_at({100, 300, 100}, {100, 100, 300}, {5.0, 5.0, 2e-3});
  EXPECT_GT(pixels_of(rasterise_on_device(mesh, {0}, kPlate), 0), 0);
}

// Against a ray cast in double through each pixel centre onto the triangle's plane.
TEST(Interpolation, BarycentricsAndDepthArePerspectiveCorrect) {
  Mesh mesh;
  mesh.triangle_at({120, 500, 200}, {90, 160, 420}, {2.0, 9.0, 4.0});
  const VisibilityBuffer buffer = rasterise_on_device(mesh, {0}, kPlate);
  const float* p = mesh.positions.data();
  const Intrinsics k = camera();
  double worst_b = 0, worst_z = 0;
  long covered = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const std::size_t at = static_cast<std::size_t>(y) * 640 + x;
      if (buffer.triangle[at] != 0) continue;
      ++covered;
      // X = s·d on the ray; X = p0 + b1(p1 − p0) + b2(p2 − p0): solve the 3×3 system by Cramer's rule.
      const double d[3] = {(x + 0.5 - k.cx) / k.fx, (y + 0.5 - k.cy) / k.fy, 1.0};
      double e1[3], e2[3], o[3];
      for (int c = 0; c < 3; ++c) {
        e1[c] = double(p[3 + c]) - p[c];
        e2[c] = double(p[6 + c]) - p[c];
        o[c] = -double(p[c]);
      }
      auto det = [](const double* a, const double* b, const double* c) {
        return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
               a[2] * (b[0] * c[1] - b[1] * c[0]);
      };
      // s·d − b1·e1 − b2·e2 = p0
      const double minus_e1[3] = {-e1[0], -e1[1], -e1[2]}, minus_e2[3] = {-e2[0], -e2[1], -e2[2]};
      const double p0[3] = {-o[0], -o[1], -o[2]};
      const double D = det(d, minus_e1, minus_e2);
      const double s = det(p0, minus_e1, minus_e2) / D;
      const double b1 = det(d, p0, minus_e2) / D, b2 = det(d, minus_e1, p0) / D;
      worst_b = std::max({worst_b, std::abs(b1 - buffer.barycentrics[2 * at]), std::abs(b2 - buffer.barycentrics[2 * at + 1])});
      worst_z = std::max(worst_z, std::abs(s - buffer.depth[at]) / s);
    }
  EXPECT_GT(covered, 10000);
  EXPECT_LT(worst_b, 1e-4);
  EXPECT_LT(worst_z, 1e-5);
}

// A region whose width and height are not whole tiles (60 × 30 against 16 × 16), with triangles that cross
// each of its edges and one in the tiles' overhang beyond its right and bottom edges: the region's buffer
// is the plate's cut to the region, pixel for pixel, for every depth test the device has.
TEST(Region, PixelsOutsideTheRegionAreNotWritten) {
  Mesh mesh;
  mesh.triangle_at({180, 230, 180}, {90, 90, 140}, {5.0, 5.0, 5.0});   // across the left and top edges
  mesh.triangle_at({250, 275, 250}, {120, 120, 145}, {5.0, 5.0, 5.0});  // across the right and bottom edges
  mesh.triangle_at({260.5, 263.5, 260.5}, {100, 100, 135}, {4.0, 4.0, 4.0});  // right of it, in its last tiles
  mesh.triangle_at({205, 240, 205}, {130.5, 130.5, 133.5}, {4.0, 4.0, 4.0});  // below it, in its last tiles
  const PixelRegion region{200, 100, 260, 130};
  const compute::DeviceInfo device = compute::Context().device();
  for (DepthTest test : {DepthTest::kTileBinning, DepthTest::kAtomicMin, DepthTest::kCompareExchange}) {
    if (test != DepthTest::kTileBinning && !device.int64_base_atomics) continue;
    if (test == DepthTest::kAtomicMin && !device.int64_extended_atomics) continue;
    const VisibilityBuffer plate = rasterise_on_device(mesh, mesh.all_ids(), kPlate, test);
    const VisibilityBuffer cut = rasterise_on_device(mesh, mesh.all_ids(), region, test);
    ASSERT_EQ(cut.triangle.size(), 60u * 30u);
    long differing = 0, covered = 0;
    for (int y = region.y0; y < region.y1; ++y)
      for (int x = region.x0; x < region.x1; ++x) {
        differing += triangle_at_pixel(cut, x, y) != triangle_at_pixel(plate, x, y);
        covered += triangle_at_pixel(cut, x, y) >= 0;
      }
    EXPECT_EQ(differing, 0) << "depth test " << static_cast<int>(test);
    EXPECT_GT(covered, 0) << "the fixture should reach into the region";
    EXPECT_EQ(pixels_of(cut, 2) + pixels_of(cut, 3), 0) << "depth test " << static_cast<int>(test);
  }
}

TEST(Region, OneOutsideThePlateIsAUsageError) {
  Mesh mesh;
  mesh.triangle_at({0, 640, 0}, {0, 0, 480}, {5.0, 5.0, 5.0});
  try {
    rasterise_twin(mesh.positions, mesh.triangles, {0}, camera(), PixelRegion{600, 0, 641, 10});
    FAIL() << "expected Error(kUsage)";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

TEST(Region, BoundingRegionHoldsThePointsWithTheMargin) {
  const std::vector<float> pixels = {10.2f, 20.7f, 30.5f, 25.0f, NAN, 3.0f, 1000.0f, 1000.0f};
  const PixelRegion r = bounding_region(pixels, {0, 1, 2}, 640, 480, 2);
  EXPECT_EQ(r.x0, 8);
  EXPECT_EQ(r.y0, 18);
  EXPECT_EQ(r.x1, 33);
  EXPECT_EQ(r.y1, 27);
  EXPECT_EQ(bounding_region(pixels, {3}, 640, 480).pixel_count(), 0);
}

TEST(TriangleIds, OneBeyondTheMeshIsAUsageErrorInTheTwin) {
  Mesh mesh;
  mesh.triangle_at({0, 640, 0}, {0, 0, 480}, {5.0, 5.0, 5.0});
  EXPECT_THROW(rasterise_twin(mesh.positions, mesh.triangles, {1}, camera(), kPlate), Error);
}

TEST(TriangleIds, OneBeyondTheMeshIsSkippedOnTheDevice) {
  Mesh mesh;
  mesh.triangle_at({0, 640, 0}, {0, 0, 480}, {5.0, 5.0, 5.0});
  const VisibilityBuffer buffer = rasterise_on_device(mesh, {5, 0}, kPlate);
  EXPECT_EQ(pixels_of(buffer, 5), 0);
  EXPECT_GT(pixels_of(buffer, 0), 0);
}

}  // namespace
}  // namespace facelab
