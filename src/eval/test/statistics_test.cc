#include "eval/statistics.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/trial.h"

namespace saki::eval {
namespace {

TEST(WilsonTest, MatchesTheClosedFormOnKnownCases) {
  // 12 of 15 at 95 %: the textbook Wilson interval [0.548, 0.930].
  const Interval a = Wilson(12, 15);
  EXPECT_NEAR(a.lo, 0.5481, 5e-4);
  EXPECT_NEAR(a.hi, 0.9295, 5e-4);
  // All or nothing stays inside [0, 1] and is not degenerate.
  const Interval none = Wilson(0, 15), all = Wilson(15, 15);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 0.2039, 5e-4);
  EXPECT_NEAR(all.lo, 0.7961, 5e-4);
  EXPECT_EQ(all.hi, 1.0);
  EXPECT_THROW(Wilson(3, 2), Error);
}

TEST(QuantileTest, NearestRank) {
  const double v[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(Quantile(v, 10, 0.5), 5);
  EXPECT_EQ(Quantile(v, 10, 0.99), 10);
  EXPECT_EQ(Quantile(v, 10, 0.0), 1);
  EXPECT_EQ(Quantile(v, 0, 0.5), 0);
}

TEST(CauseClassTest, TakesTheTextBeforeTheDetail) {
  EXPECT_EQ(CauseClass("drop: the gripper closed to 0.0 mm"), "drop");
  EXPECT_EQ(CauseClass("timeout: 1-can_disposal (plan 3)"), "timeout");
  EXPECT_EQ(CauseClass("planning failure: sample 3"), "planning failure");
}

}  // namespace
}  // namespace saki::eval
