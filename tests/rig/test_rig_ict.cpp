// The ICT-FaceKit rig as FaceLab loads it, checked against the facts in shared/rigs/ict-facekit/README.md
// and against its OBJs read independently here.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "facelab/rig.h"
#include "support/test_support.h"
#include "tiny_rig.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

// The rig as every test here sees it, loaded once per test program (from the build's cache when warm).
const Rig& ict() {
  static const Rig rig = load_rig(test::ict_rig_path());
  return rig;
}

// A plain OBJ reader, independent of the engine's: positions and faces (vertex and uv ids, 0-based).
struct PlainObj {
  std::vector<float> positions;
  std::vector<std::vector<int>> face_vertices, face_uvs;
};

PlainObj read_plain_obj(const fs::path& path) {
  PlainObj obj;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      float x, y, z;
      fields >> x >> y >> z;
      obj.positions.insert(obj.positions.end(), {x, y, z});
    } else if (tag == "f") {
      std::vector<int> vertices, uvs;
      for (std::string corner; fields >> corner;) {
        const auto slash = corner.find('/');
        vertices.push_back(std::stoi(corner.substr(0, slash)) - 1);
        uvs.push_back(std::stoi(corner.substr(slash + 1)) - 1);
      }
      obj.face_vertices.push_back(vertices);
      obj.face_uvs.push_back(uvs);
    }
  }
  return obj;
}

fs::path ict_obj(const std::string& name) { return test::ict_rig_path().parent_path() / "FaceXModel" / name; }

// Neutral + delta of one shape against that shape's OBJ.
float max_reconstruction_error(const std::vector<float>& deltas, int shape, const fs::path& obj_path) {
  const Rig& rig = ict();
  const PlainObj obj = read_plain_obj(obj_path);
  EXPECT_EQ(obj.positions.size(), rig.neutral.size());
  const std::size_t base = std::size_t(shape) * rig.vertex_count * 3;
  float error = 0;
  for (std::size_t i = 0; i < rig.neutral.size() && i < obj.positions.size(); ++i)
    error = std::max(error, std::abs(rig.neutral[i] + deltas[base + i] - obj.positions[i]));
  return error;
}

TEST(IctRig, HasTheReadmesCounts) {
  const Rig& rig = ict();
  EXPECT_EQ(rig.name, "ict-facekit");
  EXPECT_EQ(rig.units, "cm");
  EXPECT_EQ(rig.vertex_count, 26719);
  EXPECT_EQ(rig.face_count, 26384);
  EXPECT_EQ(rig.triangle_count(), 52220);
  EXPECT_EQ(rig.uvs.size(), 2u * 28911);
}

TEST(IctRig, Has53ExpressionsInRigJsonOrder) {
  const Rig& rig = ict();
  ASSERT_EQ(rig.expression_count(), 53);
  EXPECT_EQ(rig.expression_names.front(), "browDown_L");
  EXPECT_GE(rig.expression_index("jawOpen"), 0);
  EXPECT_EQ(rig.expression_deltas.size(), 53u * 26719 * 3);
}

TEST(IctRig, Has100IdentityModesOfWhichTheSolverUses50) {
  const Rig& rig = ict();
  EXPECT_EQ(rig.identity_count(), 100);
  EXPECT_EQ(rig.identity_names[3], "identity003");
  EXPECT_EQ(rig.identity_solver_modes, 50);
  EXPECT_FLOAT_EQ(rig.identity_weight_stddev, 1.0f);
  EXPECT_EQ(rig.identity_deltas.size(), 100u * 26719 * 3);
}

TEST(IctRig, Ibug68LandmarksAreRigJsonsList) {
  const auto& ibug = ict().landmarks.at("ibug68");
  ASSERT_EQ(ibug.size(), 68u);
  EXPECT_EQ(ibug[0], 1225);
  EXPECT_EQ(ibug[8], 966);
  EXPECT_EQ(ibug[30], 4857);  // the nose tip
  EXPECT_EQ(ibug[51], 0);     // upper lip middle
  EXPECT_EQ(ict().landmarks.at("ibug68_jawline").size(), 68u);
}

TEST(IctRig, FaceRegionIsTheReadmesRange) {
  const RigRegion& face = ict().region("face");
  EXPECT_EQ(face.first_vertex, 0);
  EXPECT_EQ(face.last_vertex, 9408);
  EXPECT_EQ(face.first_face, 0);
  EXPECT_EQ(face.last_face, 9229);
  EXPECT_EQ(ict().region("eyelashes").last_vertex, 26718);
}

TEST(IctRig, JawContoursHave17ListsStartingAtTheLandmarks) {
  const Rig& rig = ict();
  const auto& jaw = rig.contours.at("jaw");
  ASSERT_EQ(jaw.size(), 17u);
  EXPECT_EQ(rig.contours.at("jaw_forward").size(), 17u);
  for (int k = 0; k < 17; ++k) EXPECT_EQ(jaw[k].front(), rig.landmarks.at("ibug68")[k]) << "contour " << k;
  EXPECT_EQ(jaw[0].size(), 13u);
}

TEST(IctRig, JawOpenReconstructsItsObj) {
  const Rig& rig = ict();
  EXPECT_LT(max_reconstruction_error(rig.expression_deltas, rig.expression_index("jawOpen"),
                                     ict_obj("jawOpen.obj")),
            1e-5f);
}

TEST(IctRig, Identity003ReconstructsItsObj) {
  EXPECT_LT(max_reconstruction_error(ict().identity_deltas, 3, ict_obj("identity003.obj")), 1e-5f);
}

TEST(IctRig, NeutralMatchesItsObj) {
  const PlainObj obj = read_plain_obj(ict_obj("generic_neutral_mesh.obj"));
  EXPECT_EQ(ict().neutral, obj.positions);
}

TEST(IctRig, TrianglesAreTheObjFacesSplitAlongTheirFirstCorner) {
  const Rig& rig = ict();
  const PlainObj obj = read_plain_obj(ict_obj("generic_neutral_mesh.obj"));
  ASSERT_EQ(obj.face_vertices.size(), std::size_t(rig.face_count));
  ASSERT_EQ(rig.first_triangle.size(), std::size_t(rig.face_count) + 1);
  EXPECT_EQ(rig.first_triangle.back(), rig.triangle_count());
  int quads = 0, mismatches = 0;
  for (int f = 0; f < rig.face_count; ++f) {
    const auto& v = obj.face_vertices[f];
    const auto& t = obj.face_uvs[f];
    const int first = rig.first_triangle[f];
    ASSERT_EQ(rig.first_triangle[f + 1] - first, int(v.size()) - 2) << "face " << f;
    quads += v.size() == 4;
    for (int k = 0; k + 2 < int(v.size()); ++k)
      for (int c = 0; c < 3; ++c) {
        const int corner = c == 0 ? 0 : k + c;
        mismatches += rig.triangles[3 * (first + k) + c] != v[corner];
        mismatches += rig.triangle_uvs[3 * (first + k) + c] != t[corner];
      }
  }
  EXPECT_EQ(quads, 25836);
  EXPECT_EQ(mismatches, 0);
}

TEST(IctRig, CachedLoadEqualsParsedLoad) {
  const test::ScopedCacheRoot cache_root(test::scratch_dir() / "cache");
  RigLoadOptions parse_only;
  parse_only.use_cache = false;
  const Rig parsed = load_rig(test::ict_rig_path(), parse_only);
  load_rig(test::ict_rig_path());
  RigLoadTimings timings;
  const Rig cached = load_rig(test::ict_rig_path(), {}, &timings);
  EXPECT_TRUE(timings.from_cache);
  EXPECT_EQ(cached.neutral, parsed.neutral);
  EXPECT_EQ(cached.triangles, parsed.triangles);
  EXPECT_EQ(cached.triangle_uvs, parsed.triangle_uvs);
  EXPECT_EQ(cached.uvs, parsed.uvs);
  EXPECT_EQ(cached.first_triangle, parsed.first_triangle);
  EXPECT_TRUE(cached.expression_deltas == parsed.expression_deltas);
  EXPECT_TRUE(cached.identity_deltas == parsed.identity_deltas);
  EXPECT_EQ(cached.topology_hash, parsed.topology_hash);
  EXPECT_EQ(cached.content_hash, parsed.content_hash);
}

TEST(IctRig, IdentityModesOptionLoadsTheSolverModesOnly) {
  RigLoadOptions options;
  options.identity_modes = 50;
  const Rig rig = load_rig(test::ict_rig_path(), options);
  EXPECT_EQ(rig.identity_count(), 50);
  EXPECT_EQ(rig.identity_solver_modes, 50);
  EXPECT_EQ(rig.topology_hash, ict().topology_hash);
  EXPECT_TRUE(
      std::equal(rig.identity_deltas.begin(), rig.identity_deltas.end(), ict().identity_deltas.begin()));
}

}  // namespace
}  // namespace facelab
