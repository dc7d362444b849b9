// With an uncreatable PoCL cache folder PoCL lists no device; FaceLab's error must say why and what to do.
#include <gtest/gtest.h>

#include <cstdlib>

#include "facelab/compute.h"
#include "facelab/error.h"

namespace facelab::compute {
namespace {

TEST(ListDevices, UncreatablePoclCacheDirGivesADeviceErrorThatExplainsIt) {
  // Nothing may create a folder under /proc, not even root. This must run before any other OpenCL call in
  // the process, hence its own executable.
  setenv("POCL_CACHE_DIR", "/proc/facelab-no-cache", 1);
  try {
    const std::vector<DeviceInfo> devices = list_devices();
    // Another OpenCL platform (a GPU driver) may still report devices; then there is nothing to explain.
    for (const DeviceInfo& d : devices) EXPECT_EQ(d.platform.find("Portable"), std::string::npos) << d.name;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kDevice);
    EXPECT_NE(e.message().find("POCL_CACHE_DIR=/proc/facelab-no-cache"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("POCL_DEBUG=all"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("$HOME/.cache/pocl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace facelab::compute
