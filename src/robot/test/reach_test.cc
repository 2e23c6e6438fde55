// The robot must reach the places the paper's tasks need (issue: floor bin ~0.4 m high, table top
// ~0.75 m, wall board 0.9–1.6 m), with the base held where it would stand and an orientation that
// the task allows (top-down into a bin, a side or top grasp on a table, facing a board).
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "robot/ik.h"
#include "robot/model.h"
#include "testing/bundled.h"

namespace saki::robot {
namespace {

constexpr double kPi = std::numbers::pi;

// A TCP orientation with approach axis (z) along `approach`, rolled by `roll` about it.
core::SO3 Approach(Eigen::Vector3d approach, double roll) {
  approach.normalize();
  const Eigen::Vector3d ref =
      std::abs(approach.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = ref.cross(approach).normalized();
  Eigen::Matrix3d R;
  R << y.cross(approach), y, approach;
  return core::SO3::FromMatrix(R) * core::SO3::RotZ(roll);
}

// Whether `arm` reaches p_W (1 mm, 1°) with the base at the origin, for any of the approach
// directions and any of 8 rolls about them, from the home posture or a few seeded restarts.
bool Reachable(const Model& model, const std::string& arm, const Eigen::Vector3d& p_W,
               const std::vector<Eigen::Vector3d>& approaches) {
  IkOptions options;
  options.position_tolerance = 1e-3;
  options.rotation_tolerance = kPi / 180;
  options.free.assign(model.nz(), false);
  const ArmDescription& a = model.arm(arm);
  for (int i = 0; i < a.dof(); ++i) options.free[a.first_index + i] = true;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<> u(0.1, 0.9);
  for (const Eigen::Vector3d& approach : approaches) {
    for (int roll = 0; roll < 8; ++roll) {
      const IkTarget target{a.tcp, core::SE3(Approach(approach, roll * kPi / 4), p_W)};
      for (int start = 0; start < 30; ++start) {
        Eigen::VectorXd z = model.HomeConfiguration();
        for (int i = 0; start > 0 && i < a.dof(); ++i) {
          const int k = a.first_index + i;
          z[k] = model.lower()[k] + u(rng) * (model.upper()[k] - model.lower()[k]);
        }
        if (SolveIk(model, {&target, 1}, z, options).converged) return true;
      }
    }
  }
  return false;
}

class ReachTest : public ::testing::Test {
 protected:
  const Model model_ = Model::LoadMjcf(testing::BundledRobotPath());
  // The base front edge is at x = 0.37 m.
  const std::vector<Eigen::Vector3d> down_ = {{0, 0, -1}, {0.5, 0, -1}, {-0.3, 0, -1}};
  const std::vector<Eigen::Vector3d> forward_ = {
      {1, 0, 0}, {1, 0, -0.5}, {1, 0, 0.5}, {1, 0.5, 0}, {1, -0.5, 0}};
};

TEST_F(ReachTest, FloorBinFromAbove) {
  // A 0.3 m bin, 0.4 m high, its near wall 0.1 m in front of the base: the TCP 0.12 m above the
  // rim (a held can clears it) over the bin's opening.
  for (const std::string arm : {"left", "right"}) {
    const double side = arm == "left" ? 1.0 : -1.0;
    for (double x : {0.52, 0.6, 0.68}) {
      for (double y : {0.0, 0.1 * side}) {
        EXPECT_TRUE(Reachable(model_, arm, {x, y, 0.52}, down_)) << arm << " " << x << " " << y;
      }
    }
  }
}

TEST_F(ReachTest, TableTop) {
  // A 0.75 m table, its edge 0.1 m in front of the base: a can (centre 0.06 m above the top)
  // grasped from the side, and a flat object grasped from above.
  for (double x : {0.55, 0.65, 0.75, 0.85}) {
    for (double y : {0.0, 0.2}) {
      EXPECT_TRUE(Reachable(model_, "left", {x, y, 0.81}, forward_)) << "side " << x << " " << y;
    }
  }
  for (double x : {0.65, 0.75}) {
    EXPECT_TRUE(Reachable(model_, "left", {x, 0.1, 0.80}, down_)) << "top " << x;
  }
}

TEST_F(ReachTest, WallBoardFromZeroPointNineToOnePointSixMetres) {
  // A board 0.35 m in front of the base; the TCP faces it.
  for (double z = 0.9; z < 1.6 + 1e-9; z += 0.1) {
    for (double y : {0.0, 0.2}) {
      EXPECT_TRUE(Reachable(model_, "left", {0.72, y, z}, forward_)) << z << " " << y;
      EXPECT_TRUE(Reachable(model_, "right", {0.72, -y, z}, forward_)) << z << " " << -y;
    }
  }
}

}  // namespace
}  // namespace saki::robot
