// Loss-term plugins through the host (plugin/loss.h): what a built-in term declares, and the refusals, each with
// the reason and the file: another ABI major, no registration symbol, a device source that does not compile,
// a term that is not there.
#include <gtest/gtest.h>

#include "facelab/compute.h"
#include "facelab/linearize.h"
#include "facelab/loss_term.h"
#include "facelab/plugin/loss.h"
#include "support/test_support.h"

namespace facelab {
namespace {

std::string losses(const char* variant) { return std::string(FACELAB_TEST_LOSSES) + "/" + variant; }

TEST(LossHost, BuiltInTermsDeclareTheirKindAndBlocks) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  const LossTermInfo& photometric = host.loss_term("photometric");
  EXPECT_TRUE(photometric.device);
  EXPECT_TRUE(photometric.blocks & FACELAB_BLOCK_ALBEDO);
  const LossTermInfo& sparsity = host.loss_term("sparsity");
  EXPECT_FALSE(sparsity.device);
  EXPECT_EQ(sparsity.blocks, unsigned(FACELAB_BLOCK_WEIGHTS));
  for (const char* name : {"landmarks", "priors", "temporal"}) EXPECT_FALSE(host.loss_term(name).device) << name;
  EXPECT_FALSE(sparsity.config_keys.empty());
}

TEST(LossHost, AnotherAbiMajorIsRefusedNamingTheFile) {
  const PluginHost host({losses("abi2")});
  ASSERT_EQ(host.refused().size(), 1u);
  EXPECT_NE(host.refused()[0].reason.find("ABI 2."), std::string::npos) << host.refused()[0].reason;
  EXPECT_NE(host.refused()[0].reason.find("facelab_test_loss_abi2.so"), std::string::npos);
  EXPECT_TRUE(host.loss_terms().empty());
}

TEST(LossHost, ALibraryWithoutTheRegistrationSymbolIsRefused) {
  const PluginHost host({losses("no_register")});
  ASSERT_EQ(host.refused().size(), 1u);
  EXPECT_NE(host.refused()[0].reason.find("no facelab_plugin_register symbol"), std::string::npos);
}

TEST(LossHost, ADeviceSourceThatDoesNotCompileIsAKernelErrorNamingTheLibrary) {
  const PluginHost host({losses("broken_source")});
  const LossTerm term(host, "test_wrong");
  compute::Context context;
  const Error e = test::capture_error([&] { DeviceTermKernel kernel(context, term); });
  EXPECT_EQ(e.kind(), ErrorKind::kKernel);
  EXPECT_NE(e.file_path().find("facelab_test_loss_broken_source.so"), std::string::npos) << e.what();
  EXPECT_EQ(e.kernel_name(), "test_wrong_sample");
  EXPECT_NE(std::string(e.what()).find("build log"), std::string::npos);
}

TEST(LossHost, AMissingTermIsAPluginErrorListingThoseFound) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  const Error e = test::capture_error([&] { LossTerm term(host, "no_such_term"); });
  EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
  EXPECT_NE(std::string(e.what()).find("photometric"), std::string::npos) << e.what();
}

TEST(LossHost, ATermsWeightAndRobustLossComeFromItsConfig) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  const LossTerm term(host, "photometric",
                      json::Value::parse(R"({"weight": 2.5, "robust": {"kind": "cauchy", "scale": 0.1}})"));
  EXPECT_EQ(term.weight(), 2.5);
  EXPECT_EQ(term.robust().kind, RobustLoss::Kind::kCauchy);
  EXPECT_EQ(term.robust().scale, 0.1);
  const Error e = test::capture_error(
      [&] { LossTerm bad(host, "photometric", json::Value::parse(R"({"robust": {"kind": "tukey"}})"), "shot.json",
                         "solve.terms.photometric"); });
  EXPECT_EQ(e.key_name(), "solve.terms.photometric.robust.kind");
}

TEST(LossHost, ALevelWeightReplacesTheWeightAtItsPyramidLevelOnly) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  const LossTerm term(host, "landmarks", json::Value::parse(R"({"weight": 2.0, "level_weights": [0.5, 1.5]})"));
  EXPECT_EQ(term.weight(0), 0.5);
  EXPECT_EQ(term.weight(1), 1.5);
  EXPECT_EQ(term.weight(2), 2.0);
  EXPECT_EQ(term.weight(), 2.0);
}

TEST(LossHost, ANegativeLevelWeightIsRefusedWithItsKey) {
  const PluginHost host({FACELAB_TEST_PLUGIN_DIR});
  const Error e = test::capture_error([&] {
    LossTerm bad(host, "landmarks", json::Value::parse(R"({"level_weights": [0.1, -1]})"), "shot.json",
                 "solve.terms.landmarks");
  });
  EXPECT_EQ(e.key_name(), "solve.terms.landmarks.level_weights");
}

}  // namespace
}  // namespace facelab
