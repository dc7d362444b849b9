// The SDK for plugin authors (DESIGN.md §7): plugins/losses/example builds out of tree against an installed
// FaceLab (cmake --install, then find_package(FaceLab CONFIG)), loads through the plugin host, and its device
// source compiles into the linearisation kernel.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "facelab/compute.h"
#include "facelab/linearize.h"
#include "facelab/loss_term.h"
#include "support/test_support.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

// Runs `command`, its output into `log`; the test fails with the log when it does not succeed.
void run(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " >" + log.string() + " 2>&1").c_str());
  if (status != 0) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    FAIL() << command << " failed:\n" << text.str();
  }
}

TEST(SdkExample, BuildsOutOfTreeAgainstTheInstalledSdkAndLoads) {
  const fs::path dir = test::scratch_dir();
  run("cmake --install " FACELAB_TEST_BUILD_DIR " --prefix " + (dir / "sdk").string(), dir / "install.log");
  ASSERT_TRUE(fs::exists(dir / "sdk" / "lib" / "cmake" / "FaceLab" / "FaceLabConfig.cmake"));
  ASSERT_TRUE(fs::exists(dir / "sdk" / "include" / "facelab" / "plugin" / "loss.h"));
  run("cmake -S " FACELAB_TEST_SOURCE_DIR "/plugins/losses/example -B " + (dir / "build").string() +
          " -DCMAKE_PREFIX_PATH=" + (dir / "sdk").string(),
      dir / "configure.log");
  run("cmake --build " + (dir / "build").string(), dir / "build.log");
  run("cmake --install " + (dir / "build").string(), dir / "install-example.log");
  ASSERT_TRUE(fs::exists(dir / "sdk" / "lib" / "facelab" / "plugins" / "facelab_example.so"));

  const PluginHost host({dir / "sdk" / "lib" / "facelab" / "plugins"});
  EXPECT_TRUE(host.refused().empty()) << host.refused().front().reason;
  const LossTerm term(host, "example");
  EXPECT_TRUE(term.device());
  compute::Context context;
  DeviceTermKernel kernel(context, term);
  EXPECT_GT(kernel.group_size(), 0);
}

}  // namespace
}  // namespace facelab
