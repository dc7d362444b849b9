// The plugin host finds libraries on its search path and refuses broken ones with a reason naming the file
// (test plugins: plugins/test_detector.c, one folder per variant).
#include "facelab/plugin_host.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "facelab/error.h"
#include "facelab/plugin/abi.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

fs::path plugin_folder(const std::string& variant) { return fs::path(FACELAB_TEST_PLUGINS) / variant; }
fs::path plugin_file(const std::string& variant) {
  return plugin_folder(variant) / ("facelab_test_" + variant + ".so");
}

const RefusedPlugin& only_refusal(const PluginHost& host) {
  EXPECT_EQ(host.refused().size(), 1u);
  if (host.refused().empty()) throw std::runtime_error("nothing was refused");
  return host.refused().front();
}

TEST(PluginHost, ListsTheDetectorsOfAPluginFolder) {
  const PluginHost host({plugin_folder("good")});
  ASSERT_EQ(host.landmark_detectors().size(), 1u);
  const LandmarkDetectorInfo& d = host.landmark_detectors()[0];
  EXPECT_EQ(d.name, "test_good");
  EXPECT_EQ(d.version, "0.1.0");
  EXPECT_EQ(d.layout, "test4");
  EXPECT_EQ(d.point_count, 4);
  EXPECT_EQ(d.dimensions, 2);
  EXPECT_EQ(d.library, fs::canonical(plugin_file("good")));
  EXPECT_TRUE(host.refused().empty());
}

// The test plugin claims ABI 1.9; minors only append, so an older host lists it without a complaint and uses
// all it knows of it, set_frame (new in 1.1) included.
static_assert(FACELAB_PLUGIN_ABI_MAJOR == 1 && FACELAB_PLUGIN_ABI_MINOR < 9,
              "the test plugin's ABI 1.9 must be newer than the host's");
TEST(PluginHost, AcceptsANewerMinorVersion) {
  const PluginHost host({plugin_folder("good")});
  EXPECT_TRUE(host.refused().empty());
  ASSERT_EQ(host.landmark_detectors().size(), 1u);
  LandmarkDetector detector(host, "test_good");
  detector.set_frame(3);  // the test plugin then reports 3 faces
  const std::vector<std::uint8_t> grey(32 * 24 * 3, 128);
  EXPECT_EQ(detector.detect(RgbImageView{32, 24, 32 * 3, grey.data()}).size(), 3u);
}

TEST(PluginHost, RefusesAnotherAbiMajorNamingTheFileAndBothVersions) {
  const PluginHost host({plugin_folder("abi2")});
  EXPECT_TRUE(host.landmark_detectors().empty());
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_NE(r.reason.find(plugin_file("abi2").filename().string()), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("ABI 2.9"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("ABI 1."), std::string::npos) << r.reason;
}

TEST(PluginHost, RefusesALibraryWithoutTheRegisterFunction) {
  const PluginHost host({plugin_folder("no_register")});
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_NE(r.reason.find("facelab_test_no_register.so"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("no facelab_plugin_register"), std::string::npos) << r.reason;
}

TEST(PluginHost, RefusesALibraryWhoseRegistrationFailsWithThePluginsText) {
  const PluginHost host({plugin_folder("register_fails")});
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_NE(r.reason.find("facelab_test_register_fails.so"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("no licence server"), std::string::npos) << r.reason;
  EXPECT_TRUE(host.landmark_detectors().empty());
}

TEST(PluginHost, RefusesADescriptorSmallerThanAbi10) {
  const PluginHost host({plugin_folder("small_descriptor")});
  EXPECT_TRUE(host.landmark_detectors().empty());
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_NE(r.reason.find("facelab_test_small_descriptor.so"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("8 bytes"), std::string::npos) << r.reason;
}

TEST(PluginHost, AcceptsAnAbi10DescriptorWithoutSetFrame) {
  const PluginHost host({plugin_folder("abi10")});
  EXPECT_NO_THROW(host.landmark_detector("test_abi10"));
}

TEST(PluginHost, RefusesAFileThatIsNotALibrary) {
  const fs::path dir = test::scratch_dir();
  std::ofstream(dir / "facelab_broken.so") << "not an ELF file";
  const PluginHost host({dir});
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_NE(r.reason.find("facelab_broken.so"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("cannot be loaded"), std::string::npos) << r.reason;
}

TEST(PluginHost, RefusesADuplicateNameAndKeepsTheFirst) {
  const PluginHost host({plugin_folder("good"), plugin_folder("duplicate")});
  ASSERT_EQ(host.landmark_detectors().size(), 1u);
  EXPECT_EQ(host.landmark_detector("test_good").library, fs::canonical(plugin_file("good")));
  const RefusedPlugin& r = only_refusal(host);
  EXPECT_EQ(r.library, fs::canonical(plugin_file("duplicate")));
  EXPECT_NE(r.reason.find("facelab_test_duplicate.so"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("already provided by " + fs::canonical(plugin_file("good")).string()),
            std::string::npos)
      << r.reason;
}

TEST(PluginHost, SkipsFoldersThatDoNotExist) {
  const PluginHost host({test::scratch_dir() / "missing", plugin_folder("good")});
  EXPECT_EQ(host.landmark_detectors().size(), 1u);
  EXPECT_TRUE(host.refused().empty());
}

TEST(PluginHost, UnknownDetectorIsAPluginErrorNamingWhatIsThere) {
  const PluginHost host({plugin_folder("good")});
  try {
    host.landmark_detector("dlib68");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kPlugin);
    EXPECT_NE(std::string(e.what()).find("'dlib68'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found: test_good"), std::string::npos) << e.what();
  }
}

TEST(PluginSearchPath, IsFacelabPluginPathThenTheExecutablesLibFolder) {
  setenv("FACELAB_PLUGIN_PATH", "/first:/second/plugins", 1);
  const auto path = default_plugin_search_path();
  unsetenv("FACELAB_PLUGIN_PATH");
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[0], fs::path("/first"));
  EXPECT_EQ(path[1], fs::path("/second/plugins"));
  const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path();
  EXPECT_EQ(path[2], (exe / "../lib/facelab/plugins").lexically_normal());
}

TEST(PluginSearchPath, FindsPluginsThroughFacelabPluginPath) {
  setenv("FACELAB_PLUGIN_PATH", plugin_folder("good").c_str(), 1);
  const PluginHost host;
  unsetenv("FACELAB_PLUGIN_PATH");
  EXPECT_NO_THROW(host.landmark_detector("test_good"));
}

TEST(DataFiles, AreFoundThroughFacelabDataPathFirst) {
  const fs::path dir = test::scratch_dir();
  fs::create_directories(dir / "models");
  std::ofstream(dir / "models" / "m.bin") << "x";
  setenv("FACELAB_DATA_PATH", dir.c_str(), 1);
  const auto found = find_data_file("models/m.bin");
  const auto missing = find_data_file("models/none.bin");
  unsetenv("FACELAB_DATA_PATH");
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(*found, dir / "models" / "m.bin");
  EXPECT_FALSE(missing.has_value());
}

}  // namespace
}  // namespace facelab
