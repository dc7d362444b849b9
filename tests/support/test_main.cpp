// The tests' main: sets the environment defaults the build compiled in (test_defaults.h, "NAME=value")
// unless the environment already has them, then runs GoogleTest. PoCL reads POCL_CACHE_DIR when OpenCL
// is first used, so setting it here, before any test, is early enough.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "test_defaults.h"

int main(int argc, char** argv) {
  for (const char* entry : kTestDefaults) {
    const std::string e(entry);
    const auto eq = e.find('=');
    setenv(e.substr(0, eq).c_str(), e.substr(eq + 1).c_str(), /*overwrite=*/0);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
