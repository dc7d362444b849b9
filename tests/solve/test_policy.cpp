// The solve policy (docs/formats.md "Solve policy"): the defaults the issue's staged policy asks for, and the
// shot's `solve` section laid over them, with errors that name the file and the key.
#include <gtest/gtest.h>

#include <string>

#include "facelab/error.h"
#include "facelab/json.h"
#include "facelab/solve.h"

namespace facelab {
namespace {

SolvePolicy parsed(const std::string& text) { return SolvePolicy::parse(json::Value::parse(text), "shot.json"); }

// The message of the error that parsing `text` throws, or "" when it parses.
std::string refusal(const std::string& text) {
  try {
    parsed(text);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kFormat) << e.what();
    return e.what();
  }
  return "";
}

TEST(SolvePolicy, DefaultsFreeLightThenPoseThenWeightsThenIdentityWithThePoseHeldThenAlbedoThenAll) {
  const SolvePolicy p = SolvePolicy::defaults();
  ASSERT_EQ(p.stages.size(), 6u);
  EXPECT_EQ(p.stages[0].blocks.text(), "light");
  EXPECT_EQ(p.stages[1].blocks.text(), "light+pose");
  EXPECT_EQ(p.stages[2].blocks.text(), "light+pose+weights");
  EXPECT_EQ(p.stages[3].blocks.text(), "light+weights+identity");
  EXPECT_EQ(p.stages[4].blocks.text(), "light+pose+weights+albedo");
  EXPECT_EQ(p.stages[5].blocks.text(), "light+pose+weights+albedo+identity");
  EXPECT_EQ(p.tracking.blocks.text(), "light+pose+weights");
}

TEST(SolvePolicy, TheLastKeyframeStageAndTrackingEndAtFullSize) {
  const SolvePolicy p = SolvePolicy::defaults();
  EXPECT_EQ(p.stages.back().levels.back(), 0);
  EXPECT_EQ(p.tracking.levels.back(), 0);
}

TEST(SolvePolicy, AnEmptySectionIsTheDefaults) {
  const SolvePolicy p = parsed("{}"), d = SolvePolicy::defaults();
  EXPECT_EQ(p.stages.size(), d.stages.size());
  EXPECT_EQ(json::dump(p.terms), json::dump(d.terms));
  EXPECT_EQ(p.window, d.window);
}

TEST(SolvePolicy, ATermsKeysAreLaidOverItsDefaults) {
  const SolvePolicy p = parsed(R"({"terms": {"sparsity": {"weight": 0.5}}})");
  EXPECT_EQ(p.terms["sparsity"]["weight"].get<double>(), 0.5);
  EXPECT_EQ(p.terms["sparsity"]["epsilon"].get<double>(), SolvePolicy::defaults().terms["sparsity"]["epsilon"].get<double>());
}

TEST(SolvePolicy, ANullTermIsDroppedAndANewOneAdded) {
  const SolvePolicy p = parsed(R"({"terms": {"landmarks": null, "example": {"weight": 2}}})");
  EXPECT_FALSE(p.terms.contains("landmarks"));
  EXPECT_EQ(p.terms["example"]["weight"].get<double>(), 2.0);
}

TEST(SolvePolicy, StagesReplaceTheDefaultStagesAndKeepTheirOrder) {
  const SolvePolicy p = parsed(R"({"stages": [{"name": "a", "blocks": ["pose"], "iterations": 3, "levels": [1]},
                                              {"name": "b", "blocks": ["light", "weights"]}]})");
  ASSERT_EQ(p.stages.size(), 2u);
  EXPECT_EQ(p.stages[0].name, "a");
  EXPECT_EQ(p.stages[0].blocks.text(), "pose");
  EXPECT_EQ(p.stages[0].iterations, 3);
  EXPECT_EQ(p.stages[1].blocks.text(), "light+weights");
}

TEST(SolvePolicy, AnUnknownBlockIsRefusedWithItsKey) {
  const std::string why = refusal(R"({"stages": [{"blocks": ["pose", "gaze"]}]})");
  EXPECT_NE(why.find("shot.json"), std::string::npos) << why;
  EXPECT_NE(why.find("solve.stages[0].blocks[1]"), std::string::npos) << why;
}

TEST(SolvePolicy, APyramidLevelAboveSixIsRefused) {
  EXPECT_NE(refusal(R"({"tracking": {"levels": [7, 0]}})").find("levels"), std::string::npos);
}

TEST(SolvePolicy, AOneFrameWindowIsRefused) {
  EXPECT_NE(refusal(R"({"window": 1})").find("window"), std::string::npos);
}

TEST(SolvePolicy, AStageFreeingTheAlbedoAloneIsRefusedWithItsKey) {
  const std::string why = refusal(R"({"stages": [{"name": "albedo", "blocks": ["albedo"]}]})");
  EXPECT_NE(why.find("solve.stages[0].blocks"), std::string::npos) << why;
  EXPECT_NE(why.find("dense block"), std::string::npos) << why;
  EXPECT_EQ(refusal(R"({"stages": [{"name": "albedo", "blocks": ["light", "albedo"]}]})"), "");
}

TEST(SolvePolicy, TheFaceLevelsBoundIsReadAndANegativeOneIsRefusedWithItsKey) {
  EXPECT_EQ(parsed(R"({"face_levels_max_pixels": 0})").face_levels_max_pixels, 0);
  EXPECT_NE(refusal(R"({"face_levels_max_pixels": -1})").find("solve.face_levels_max_pixels"), std::string::npos);
}

TEST(SolvePolicy, AnAlbedoUpdateOtherThanAdamOrClosedFormIsRefused) {
  EXPECT_NE(refusal(R"({"albedo": {"update": "sgd"}})").find("update"), std::string::npos);
}

}  // namespace
}  // namespace facelab
