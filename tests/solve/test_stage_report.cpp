#include "facelab/solve.h"

#include <gtest/gtest.h>

namespace facelab {
namespace {

StageReport frame_report(double coarse_before, double coarse_after, double fine_before, double fine_after) {
  StageReport r;
  r.name = "tracking";
  r.levels = {{1, coarse_before, coarse_after, 6}, {0, fine_before, fine_after, 4}};
  r.iterations = 10;
  return r;
}

TEST(StageReport, AddingFramesSumsEachLevelWithItself) {
  StageReport tracking;
  tracking.add(frame_report(4.0, 2.0, 3.0, 1.0));
  tracking.add(frame_report(6.0, 3.0, 5.0, 2.5));
  ASSERT_EQ(tracking.levels.size(), 2u);
  EXPECT_EQ(tracking.levels[0].level, 1);
  EXPECT_DOUBLE_EQ(tracking.levels[0].before, 10.0);
  EXPECT_DOUBLE_EQ(tracking.levels[0].after, 5.0);
  EXPECT_EQ(tracking.levels[0].iterations, 12);
  EXPECT_EQ(tracking.levels[1].level, 0);
  EXPECT_DOUBLE_EQ(tracking.levels[1].before, 8.0);
  EXPECT_DOUBLE_EQ(tracking.levels[1].after, 3.5);
  EXPECT_EQ(tracking.iterations, 20);
}

TEST(StageReport, ALevelOnlyOneFrameRanIsKeptApart) {
  StageReport windows;
  windows.add(frame_report(4.0, 2.0, 3.0, 1.0));
  StageReport fine_only;
  fine_only.levels = {{0, 2.0, 1.5, 3}};
  windows.add(fine_only);
  ASSERT_EQ(windows.levels.size(), 2u);
  EXPECT_DOUBLE_EQ(windows.levels[0].before, 4.0);
  EXPECT_DOUBLE_EQ(windows.levels[1].before, 5.0);
  EXPECT_DOUBLE_EQ(windows.levels[1].after, 2.5);
}

TEST(StageReport, LevelCostsReadLevelByLevelInTheOrderRun) {
  EXPECT_EQ(frame_report(4.0, 2.0, 3.0, 1.0).level_costs(), "level 1: 4 -> 2, level 0: 3 -> 1");
  EXPECT_EQ(StageReport{}.level_costs(), "-");
}

}  // namespace
}  // namespace facelab
