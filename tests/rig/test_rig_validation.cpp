// facelab.rig/1 on tiny rigs: what a valid rig loads to, and that every broken input is an Error of the
// right kind naming the offending file and key.
#include <gtest/gtest.h>

#include <functional>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/rig.h"
#include "support/test_support.h"
#include "tiny_rig.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

RigLoadOptions uncached() {
  RigLoadOptions options;
  options.use_cache = false;
  return options;
}

// Loads the rig and returns the Error it must throw.
Error load_error(const fs::path& rig_json) {
  try {
    load_rig(rig_json, uncached());
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected " << rig_json << " to be refused";
  return Error(ErrorKind::kInternal, "no error");
}

TEST(TinyRig, LoadsCountsAndNames) {
  test::TinyRig tiny(test::scratch_dir());
  const Rig rig = load_rig(tiny.write(), uncached());
  EXPECT_EQ(rig.name, "tiny");
  EXPECT_EQ(rig.units, "cm");
  EXPECT_EQ(rig.vertex_count, 5);
  EXPECT_EQ(rig.face_count, 2);
  EXPECT_EQ(rig.triangle_count(), 3);
  EXPECT_EQ(rig.expression_names, (std::vector<std::string>{"smile", "blink"}));
  EXPECT_EQ(rig.identity_names, (std::vector<std::string>{"id0", "id1"}));
  EXPECT_EQ(rig.identity_solver_modes, 1);
  EXPECT_EQ(rig.expression_index("blink"), 1);
  EXPECT_EQ(rig.expression_index("frown"), -1);
}

TEST(TinyRig, ASolveUsesTheSolverModesAndAKnownIdentityKeepsItsOwnUpToTheRigs) {
  test::TinyRig tiny(test::scratch_dir());
  const Rig rig = load_rig(tiny.write(), uncached());
  EXPECT_EQ(rig.solve_identity_modes(), 1);
  EXPECT_EQ(rig.solve_identity_modes(2), 2);
  EXPECT_EQ(rig.solve_identity_modes(5), 2);
}

TEST(TinyRig, QuadsSplitAlongTheirFirstCornerAndTrianglesStay) {
  test::TinyRig tiny(test::scratch_dir());
  const Rig rig = load_rig(tiny.write(), uncached());
  EXPECT_EQ(rig.first_triangle, (std::vector<std::int32_t>{0, 2, 3}));
  EXPECT_EQ(rig.triangles, (std::vector<std::int32_t>{0, 1, 2, 0, 2, 3, 1, 4, 2}));
}

TEST(TinyRig, KeepsTheObjUvListAndCornerUvIds) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["expressions"] = json::Value::array();
  tiny.doc.erase("identity");
  write_file_atomic(tiny.file("neutral.obj"), test::tiny_obj(0, "f 1/5 2/4 3/3 4/2\nf 2/4 5/1 3/3\n"));
  const Rig rig = load_rig(tiny.write(), uncached());
  ASSERT_EQ(rig.uvs.size(), 10u);
  EXPECT_FLOAT_EQ(rig.uvs[2 * 4 + 1], 0.8f);
  EXPECT_EQ(rig.triangle_uvs, (std::vector<std::int32_t>{4, 3, 2, 4, 2, 1, 3, 0, 2}));
}

TEST(TinyRig, DeltasAreTargetMinusNeutralShapeMajor) {
  test::TinyRig tiny(test::scratch_dir());
  const Rig rig = load_rig(tiny.write(), uncached());
  ASSERT_EQ(rig.expression_deltas.size(), 2u * 5 * 3);
  ASSERT_EQ(rig.identity_deltas.size(), 2u * 5 * 3);
  const int blink_vertex4_x = 1 * 5 * 3 + 4 * 3 + 0;
  EXPECT_FLOAT_EQ(rig.expression_deltas[blink_vertex4_x], 2.0f);
  EXPECT_FLOAT_EQ(rig.expression_deltas[blink_vertex4_x + 1], 0.0f);
  EXPECT_NEAR(rig.identity_deltas[1 * 5 * 3 + 0], 0.2f, 1e-6);
  EXPECT_FLOAT_EQ(rig.neutral[4 * 3 + 1], 0.5f);
}

TEST(TinyRig, IdentityModesOptionReadsTheFirstModesOnly) {
  test::TinyRig tiny(test::scratch_dir());
  RigLoadOptions options = uncached();
  options.identity_modes = 1;
  const Rig rig = load_rig(tiny.write(), options);
  EXPECT_EQ(rig.identity_names, (std::vector<std::string>{"id0"}));
  EXPECT_EQ(rig.identity_deltas.size(), 5u * 3);
}

TEST(TinyRig, LandmarksRegionsAndContoursAreRead) {
  test::TinyRig tiny(test::scratch_dir());
  const Rig rig = load_rig(tiny.write(), uncached());
  EXPECT_EQ(rig.landmarks.at("ibug68"), (std::vector<int>{0, 4}));
  EXPECT_EQ(rig.region("face").last_vertex, 3);
  EXPECT_EQ(rig.region("face").last_face, 0);
  EXPECT_EQ(rig.region("tip").vertex_list, (std::vector<int>{4}));
  EXPECT_EQ(rig.contours.at("jaw"), (std::vector<std::vector<int>>{{0, 1}, {4}}));
}

TEST(TinyRig, UnknownRegionIsAValidationErrorNamingTheRig) {
  test::TinyRig tiny(test::scratch_dir());
  const fs::path path = tiny.write();
  const Rig rig = load_rig(path, uncached());
  try {
    rig.region("scalp");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kValidation);
    EXPECT_EQ(fs::path(e.file_path()), path);
    EXPECT_EQ(e.key_name(), "regions.scalp");
  }
}

TEST(BrokenRig, TargetWithFewerVerticesNamesTheTarget) {
  test::TinyRig tiny(test::scratch_dir());
  write_file_atomic(tiny.file("blink.obj"), test::tiny_obj(2, "f 1/1 2/2 3/3 4/4\nf 2/2 5/5 3/3\n", 4));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("blink.obj"));
  EXPECT_EQ(e.key_name(), "expressions[1].file");
}

TEST(BrokenRig, TargetWithDifferentFacesNamesTheTarget) {
  test::TinyRig tiny(test::scratch_dir());
  write_file_atomic(tiny.file("id1.obj"), test::tiny_obj(0.2f, "f 1/1 2/2 3/3 4/4\nf 2/2 5/5 4/4\n"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("id1.obj"));
  EXPECT_EQ(e.key_name(), "identity.modes[1].file");
}

TEST(BrokenRig, TargetWithFewerFacesNamesTheTarget) {
  test::TinyRig tiny(test::scratch_dir());
  write_file_atomic(tiny.file("smile.obj"), test::tiny_obj(1, "f 1/1 2/2 3/3 4/4\n"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("smile.obj"));
}

TEST(BrokenRig, DuplicateExpressionNameIsAValidationError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["expressions"][1]["name"] = "smile";
  const fs::path path = tiny.write();
  const Error e = load_error(path);
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(fs::path(e.file_path()), path);
  EXPECT_EQ(e.key_name(), "expressions[1].name");
}

TEST(BrokenRig, DuplicateIdentityNameIsAValidationError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["identity"]["modes"][1]["name"] = "id0";
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "identity.modes[1].name");
}

TEST(BrokenRig, LandmarkBeyondTheVerticesNamesItsKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["landmarks"]["ibug68"][1] = 5;
  const fs::path path = tiny.write();
  const Error e = load_error(path);
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(fs::path(e.file_path()), path);
  EXPECT_EQ(e.key_name(), "landmarks.ibug68[1]");
}

TEST(BrokenRig, RegionVertexRangeBeyondTheVerticesNamesItsKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["regions"]["face"]["vertices"] = {0, 5};
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "regions.face.vertices[1]");
}

TEST(BrokenRig, RegionFaceRangeBeyondTheFacesNamesItsKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["regions"]["face"]["faces"] = {0, 2};
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "regions.face.faces[1]");
}

TEST(BrokenRig, RegionVertexListBeyondTheVerticesNamesItsKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["regions"]["tip"]["vertices"] = {4, -1};
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "regions.tip.vertices[1]");
}

TEST(BrokenRig, ContourBeyondTheVerticesNamesItsKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["contours"]["jaw"][1][0] = 99;
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "contours.jaw[1][0]");
}

TEST(BrokenRig, SolverModesAboveTheModesIsAValidationError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["identity"]["solver_modes"] = 3;
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.key_name(), "identity.solver_modes");
}

TEST(BrokenRig, MissingTargetObjIsAnIoErrorNamingIt) {
  test::TinyRig tiny(test::scratch_dir());
  fs::remove(tiny.file("smile.obj"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("smile.obj"));
  EXPECT_EQ(e.key_name(), "expressions[0].file");
}

TEST(BrokenRig, MissingNeutralObjIsAnIoErrorNamingIt) {
  test::TinyRig tiny(test::scratch_dir());
  fs::remove(tiny.file("neutral.obj"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("neutral.obj"));
  EXPECT_EQ(e.key_name(), "neutral");
}

TEST(BrokenRig, MissingKeyIsAFormatErrorNamingIt) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc.erase("neutral");
  const fs::path path = tiny.write();
  const Error e = load_error(path);
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(fs::path(e.file_path()), path);
  EXPECT_EQ(e.key_name(), "neutral");
}

TEST(BrokenRig, WrongTypeIsAFormatErrorNamingTheKey) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["expressions"][0]["file"] = 7;
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "expressions[0].file");
}

TEST(BrokenRig, OtherFormatVersionIsAFormatError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["format"] = "facelab.rig/2";
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "format");
}

TEST(BrokenRig, OtherFormatNameIsAFormatError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["format"] = "facelab.shot/1";
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "format");
}

TEST(BrokenRig, CorrectivesAreRefusedUntilEvaluationSupportsThem) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["correctives"] = json::Value::parse(R"([{"name": "smile_blink", "of": ["smile", "blink"],
                                                     "file": "smile.obj"}])");
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "correctives");
}

TEST(BrokenRig, OtherAxesAreAFormatError) {
  test::TinyRig tiny(test::scratch_dir());
  tiny.doc["axes"]["up"] = "+z";
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.key_name(), "axes.up");
}

TEST(BrokenRig, FaceCornerWithoutUvIsAFormatErrorNamingTheNeutral) {
  test::TinyRig tiny(test::scratch_dir());
  write_file_atomic(tiny.file("neutral.obj"), test::tiny_obj(0, "f 1 2 3 4\nf 2/2 5/5 3/3\n"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("neutral.obj"));
  EXPECT_EQ(e.key_name(), "neutral");
}

TEST(BrokenRig, FaceBeyondTheVerticesIsAFormatErrorNamingTheNeutral) {
  test::TinyRig tiny(test::scratch_dir());
  write_file_atomic(tiny.file("neutral.obj"), test::tiny_obj(0, "f 1/1 2/2 3/3 6/4\nf 2/2 5/5 3/3\n"));
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("neutral.obj"));
}

TEST(BrokenRig, MalformedTargetVertexIsAParseErrorNamingTheTarget) {
  test::TinyRig tiny(test::scratch_dir());
  std::string obj = test::tiny_obj(1);
  obj.replace(obj.find("v 1 0 0"), 7, "v 1 zero 0");
  write_file_atomic(tiny.file("smile.obj"), obj);
  const Error e = load_error(tiny.write());
  EXPECT_EQ(e.kind(), ErrorKind::kParse);
  EXPECT_EQ(fs::path(e.file_path()), tiny.file("smile.obj"));
}

}  // namespace
}  // namespace facelab
