#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/so3.h"
#include "perception/hold_internal.h"

namespace saki::perception::internal {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// A hand on a 15 x 5 x 4 cm box held from above (the eraser's grip in record-demo): a palm 1 cm
// over its top face and fingertips over the top of one long side, in the box's frame; and a
// forearm farther than the hold's reach, which does not count.
std::vector<Vector3d> HandInBox() {
  std::vector<Vector3d> hand;
  for (double x = -0.04; x <= 0.04; x += 0.005) {
    for (double y = -0.02; y <= 0.02; y += 0.005) hand.push_back(Vector3d(x, y, 0.03));
    for (double z = 0.01; z <= 0.02; z += 0.005) hand.push_back(Vector3d(x, 0.035, z));
  }
  for (double x = 0.15; x <= 0.3; x += 0.01) hand.push_back(Vector3d(x, 0, 0.06));
  return hand;
}

std::vector<Vector3d> InWorld(const Matrix3d& R, const Vector3d& p,
                              const std::vector<Vector3d>& local) {
  std::vector<Vector3d> out;
  for (const Vector3d& q : local) out.push_back(R * q + p);
  return out;
}

TEST(HoldTest, TheDirectionIsTheHandsSideInTheBoxFrame) {
  const Matrix3d R = core::SO3::Exp(Vector3d(0.3, -1.1, 0.4)).matrix();
  const Vector3d p(0.4, -0.2, 0.8);
  const std::optional<Vector3d> d = HoldDirection(R, p, InWorld(R, p, HandInBox()));
  ASSERT_TRUE(d.has_value());
  // Mostly the palm over the top (+z), the fingertips pull it toward +y; the forearm left out.
  EXPECT_NEAR(d->norm(), 1.0, 1e-12);
  EXPECT_GT(d->z(), 0.8);
  EXPECT_GT(d->y(), 0.1);
  EXPECT_NEAR(d->x(), 0.0, 1e-9);
  // The same hold wherever the box is carried.
  const Matrix3d R2 = core::SO3::Exp(Vector3d(-0.7, 0.2, 2.0)).matrix();
  const std::optional<Vector3d> d2 =
      HoldDirection(R2, Vector3d(1, 0.3, 1.2), InWorld(R2, Vector3d(1, 0.3, 1.2), HandInBox()));
  ASSERT_TRUE(d2.has_value());
  EXPECT_LT(HoldTurn(*d2, *d), 1e-6);
  EXPECT_EQ(HoldCost(HoldTurn(*d2, *d)), 0.0);
}

TEST(HoldTest, AFitRolledAQuarterTurnPutsTheHandOnAnotherSide) {
  const Matrix3d R = Matrix3d::Identity();
  const Vector3d p = Vector3d::Zero();
  const std::vector<Vector3d> hand = InWorld(R, p, HandInBox());
  const Vector3d reference = *HoldDirection(R, p, hand);
  // The same points read with the box rolled a quarter turn about its long (x) axis, as a
  // wrong fit under the hand has it: the hand is on the box's other side.
  const Matrix3d rolled = core::SO3::RotX(std::numbers::pi / 2).matrix();
  const Vector3d d = *HoldDirection(rolled, p, hand);
  EXPECT_GT(HoldTurn(d, reference), 0.9);  // [rad]
  EXPECT_GT(HoldCost(HoldTurn(d, reference)), 10.0);
  // Rolled a half turn it is the same box (its symmetry): no disagreement.
  const Matrix3d half = core::SO3::RotX(std::numbers::pi).matrix();
  EXPECT_LT(HoldTurn(*HoldDirection(half, p, hand), reference), 1e-6);
  // The cost: none within 0.35 rad, growing beyond it, capped.
  EXPECT_EQ(HoldCost(0.3), 0.0);
  EXPECT_GT(HoldCost(0.6), HoldCost(0.5));
  EXPECT_GT(HoldCost(0.5), 0.0);
  EXPECT_EQ(HoldCost(std::numbers::pi), kHoldCap);
}

TEST(HoldTest, TooFewHandPointsNearTheBoxOrNotFinite) {
  std::vector<Vector3d> hand(9, Vector3d(0, 0, 0.03));
  EXPECT_FALSE(HoldDirection(Matrix3d::Identity(), Vector3d::Zero(), hand).has_value());
  hand.push_back(Vector3d(0, 0, 0.03));
  EXPECT_TRUE(HoldDirection(Matrix3d::Identity(), Vector3d::Zero(), hand).has_value());
  // Far points (a forearm) and non-finite ones do not count.
  hand.assign(20, Vector3d(0.5, 0, 0));
  hand.push_back(Vector3d(std::nan(""), 0, 0));
  EXPECT_FALSE(HoldDirection(Matrix3d::Identity(), Vector3d::Zero(), hand).has_value());
}

}  // namespace
}  // namespace saki::perception::internal
