// Device discovery and selection: what `--device` / FACELAB_DEVICE accept and how a bad spec is reported.
#include <gtest/gtest.h>

#include "support/test_support.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "facelab/compute.h"
#include "facelab/error.h"

namespace facelab::compute {
namespace {

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}


TEST(ListDevices, FindsAtLeastOneDeviceWithItsProperties) {
  const std::vector<DeviceInfo> devices = list_devices();
  ASSERT_GE(devices.size(), 1u);
  for (std::size_t i = 0; i < devices.size(); ++i) {
    EXPECT_EQ(devices[i].index, static_cast<int>(i));
    EXPECT_FALSE(devices[i].name.empty());
    EXPECT_FALSE(devices[i].platform.empty());
    EXPECT_GT(devices[i].compute_units, 0u);
    EXPECT_GT(devices[i].global_memory, 0u);
    EXPECT_NE(devices[i].device(), nullptr);
  }
}

TEST(SelectDevice, ByIndexReturnsThatDevice) {
  const std::vector<DeviceInfo> devices = list_devices();
  const DeviceInfo last = select_device(std::to_string(devices.size() - 1));
  EXPECT_EQ(last.index, static_cast<int>(devices.size() - 1));
  EXPECT_EQ(last.device(), devices.back().device());
}

TEST(SelectDevice, ByNameSubstringIgnoresCase) {
  const DeviceInfo first = list_devices().front();
  const std::string part = upper(first.name.substr(0, std::min<std::size_t>(first.name.size(), 6)));
  EXPECT_EQ(select_device(part).name.substr(0, 6), first.name.substr(0, 6));
}

TEST(SelectDevice, MatchesThePlatformNameToo) {
  const DeviceInfo first = list_devices().front();
  EXPECT_EQ(select_device(first.platform).platform, first.platform);
}

TEST(SelectDevice, UnknownSpecIsAUsageErrorListingTheDevices) {
  const std::vector<DeviceInfo> devices = list_devices();
  try {
    select_device("no-such-accelerator");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(e.message().find("'no-such-accelerator'"), std::string::npos) << e.what();
    for (const DeviceInfo& d : devices) EXPECT_NE(e.message().find(d.name), std::string::npos) << e.what();
  }
}

TEST(SelectDevice, IndexPastTheLastDeviceIsAUsageError) {
  const std::size_t count = list_devices().size();
  try {
    select_device(std::to_string(count));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
  }
}

TEST(SelectDevice, EmptySpecReadsFacelabDevice) {
  test::ScopedEnv env("FACELAB_DEVICE", "no-such-accelerator");
  try {
    select_device();
    FAIL() << "expected FACELAB_DEVICE to be used";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(e.message().find("FACELAB_DEVICE"), std::string::npos) << e.what();
  }
}

TEST(SelectDevice, DefaultIsTheLargestGpuElseTheFirstDevice) {
  test::ScopedEnv env("FACELAB_DEVICE", nullptr);
  const std::vector<DeviceInfo> devices = list_devices();
  const DeviceInfo* expected = &devices.front();
  for (const DeviceInfo& d : devices)
    if (d.is_gpu && (!expected->is_gpu || d.compute_units > expected->compute_units)) expected = &d;
  EXPECT_EQ(select_device().index, expected->index);
}

TEST(Context, HasAProfilingQueueOnTheSelectedDevice) {
  Context context("0");
  EXPECT_EQ(context.device().index, 0);
  const cl_command_queue_properties properties = context.queue().getInfo<CL_QUEUE_PROPERTIES>();
  EXPECT_TRUE(properties & CL_QUEUE_PROFILING_ENABLE);
  EXPECT_FALSE(properties & CL_QUEUE_OUT_OF_ORDER_EXEC_MODE_ENABLE);
}

TEST(Check, FailureIsADeviceErrorNamingTheCallTheCodeAndTheKernel) {
  try {
    check(CL_OUT_OF_RESOURCES, "enqueueing the blend", "rig_evaluate");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kDevice);
    EXPECT_EQ(e.kernel_name(), "rig_evaluate");
    EXPECT_NE(e.message().find("enqueueing the blend"), std::string::npos);
    EXPECT_NE(e.message().find("CL_OUT_OF_RESOURCES"), std::string::npos);
  }
  EXPECT_NO_THROW(check(CL_SUCCESS, "anything"));
}

TEST(ErrorName, NamesTheOpenCLCode) {
  EXPECT_STREQ(error_name(CL_INVALID_KERNEL_ARGS), "CL_INVALID_KERNEL_ARGS");
  EXPECT_STREQ(error_name(CL_BUILD_PROGRAM_FAILURE), "CL_BUILD_PROGRAM_FAILURE");
  EXPECT_STREQ(error_name(-12345), "unknown OpenCL error");
}

}  // namespace
}  // namespace facelab::compute
