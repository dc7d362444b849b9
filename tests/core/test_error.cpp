#include "facelab/error.h"

#include <gtest/gtest.h>

namespace facelab {

TEST(Error, MessageNamesFileKeyFrameAndKernelInOrder) {
  const Error e = Error(ErrorKind::kFormat, "expected a number")
                      .kernel("rig_evaluate").frame(12).key("camera.fx").file("shot.json");
  EXPECT_STREQ(e.what(), "shot.json: camera.fx: frame 12: kernel rig_evaluate: expected a number");
  EXPECT_EQ(e.kind(), ErrorKind::kFormat);
  EXPECT_EQ(e.file_path(), "shot.json");
  EXPECT_EQ(e.key_name(), "camera.fx");
  EXPECT_EQ(e.frame_number(), 12);
}

TEST(Error, MessageWithoutContextIsTheBareMessage) {
  EXPECT_STREQ(Error(ErrorKind::kDevice, "no OpenCL device").what(), "no OpenCL device");
  EXPECT_FALSE(Error(ErrorKind::kDevice, "x").frame_number().has_value());
}

TEST(Error, KindsHaveNames) {
  EXPECT_STREQ(to_string(ErrorKind::kIo), "io");
  EXPECT_STREQ(to_string(ErrorKind::kKernel), "kernel");
}

}  // namespace facelab
