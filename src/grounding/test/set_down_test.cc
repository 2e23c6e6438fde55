#include "grounding/set_down.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace saki::grounding {
namespace {

using Eigen::Vector2d;
using ::testing::HasSubstr;

Footprint Rect(Vector2d centre, double yaw, Vector2d size, double top = 0.77) {
  Footprint f;
  f.pose = core::SE2(centre, yaw);
  f.half = 0.5 * size;
  f.top = top;
  return f;
}

TEST(FootprintTest, GapAndDepthOfATurnedRectangleAndADisk) {
  const Footprint r = Rect({1, 2}, M_PI / 2, {0.4, 0.2});  // 0.2 along world x, 0.4 along y
  EXPECT_NEAR(r.Gap({1.0, 2.3}), 0.1, 1e-12);
  EXPECT_NEAR(r.Gap({1.2, 2.0}), 0.1, 1e-12);
  EXPECT_NEAR(r.Gap({1.4, 2.5}), std::hypot(0.3, 0.3), 1e-12);
  EXPECT_EQ(r.Gap({1.05, 2.1}), 0.0);
  EXPECT_NEAR(r.Depth({1.05, 2.1}), 0.05, 1e-12);
  EXPECT_NEAR(r.Depth({1.0, 2.3}), -0.1, 1e-12);
  Footprint d;
  d.radius = 0.1;
  EXPECT_NEAR(d.Gap({0.3, 0.4}), 0.4, 1e-12);
  EXPECT_NEAR(d.Depth({0.03, 0.04}), 0.05, 1e-12);
}

TEST(SetDownTest, AClearReleaseIsKept) {
  SetDownRequest q;
  q.release = {0.5, 0};
  q.object_radius = 0.04;
  q.reference = Rect({0, 0}, 0, {0.3, 0.2});
  q.required_gap = 0.08;
  const SetDownShift s = FindSetDownShift(q);
  ASSERT_TRUE(s.found);
  EXPECT_EQ(s.shift, Vector2d::Zero());
}

TEST(SetDownTest, AReleaseOnTheReferenceMovesRadiallyToTheRequiredGap) {
  SetDownRequest q;
  q.release = {0.2, 0.05};
  q.object_radius = 0.04;
  q.reference = Rect({0, 0}, 0.3, {0.3, 0.2});
  q.required_gap = 0.05;
  const SetDownShift s = FindSetDownShift(q);
  ASSERT_TRUE(s.found);
  const Vector2d to = q.release + s.shift;
  EXPECT_NEAR(q.reference.Gap(to), q.required_gap + q.object_radius, 1e-9);
  EXPECT_NEAR(s.shift.normalized().dot(q.release.normalized()), 1.0, 1e-9);  // radial
}

TEST(SetDownTest, TheSupportsEdgeTurnsTheShiftOrRefusesIt) {
  SetDownRequest q;
  q.release = {0.2, 0.0};
  q.object_radius = 0.04;
  q.reference = Rect({0, 0}, 0, {0.3, 0.2});
  q.required_gap = 0.05;
  // The table ends at x = 0.26: radially (+x) the cup would stand at x = 0.24, 0.02 m from the
  // edge (its radius is 0.04).
  q.support = Rect({-0.04, 0}, 0, {0.6, 1.0}, 0.75);
  const SetDownShift s = FindSetDownShift(q);
  ASSERT_TRUE(s.found);
  const Vector2d to = q.release + s.shift;
  EXPECT_GE(q.reference.Gap(to), q.required_gap + q.object_radius - 1e-9);
  EXPECT_GE(q.support->Depth(to), q.object_radius - 1e-9);
  EXPECT_GT(std::abs(s.shift.y()), 0.05);  // it went round the tray's side
  // A table no larger than the tray leaves nowhere to set the cup down.
  q.support = Rect({0, 0}, 0, {0.32, 0.22}, 0.75);
  const SetDownShift none = FindSetDownShift(q);
  EXPECT_FALSE(none.found);
  EXPECT_THAT(none.reason, HasSubstr("no set-down 0.050 m clear"));
}

}  // namespace
}  // namespace saki::grounding
