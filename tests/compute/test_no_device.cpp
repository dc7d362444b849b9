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
  std::vector<DeviceInfo> devices;
  try {
    devices = list_devices();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kDevice);
    EXPECT_NE(e.message().find("POCL_CACHE_DIR=/proc/facelab-no-cache"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("POCL_DEBUG=all"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("$HOME/.cache/pocl"), std::string::npos) << e.what();
    return;
  }
  // Without an error there must be devices, from another OpenCL platform (a GPU driver): then there is
  // nothing to explain. An empty list is the silence this test is for.
  ASSERT_FALSE(devices.empty()) << "list_devices() found no device and raised no error saying why";
  for (const DeviceInfo& d : devices) EXPECT_EQ(d.platform.find("Portable"), std::string::npos) << d.name;
}

}  // namespace
}  // namespace facelab::compute
