#include "robot/ik.h"

#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "testing/bundled.h"

namespace saki::robot {
namespace {

std::vector<bool> ArmOnly(const Model& model, const std::string& arm) {
  std::vector<bool> free(model.nz(), false);
  for (int i = 0; i < model.arm(arm).dof(); ++i) free[model.arm(arm).first_index + i] = true;
  return free;
}

TEST(IkTest, ReachesPosesOfRandomConfigurations) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<> u(0.0, 1.0);
  int converged = 0;
  constexpr int kTrials = 100;
  for (int trial = 0; trial < kTrials; ++trial) {
    Eigen::VectorXd z = model.HomeConfiguration();
    for (int i = 3; i < model.nz(); ++i) {
      // Within the middle half of each range: a reachable target near the start posture.
      z[i] += 0.25 * (u(rng) - 0.5) * (model.upper()[i] - model.lower()[i]);
      z[i] = std::clamp(z[i], model.lower()[i], model.upper()[i]);
    }
    const IkTarget target{model.arm("left").tcp, model.Pose(model.arm("left").tcp, z)};
    IkOptions options;
    options.free = ArmOnly(model, "left");
    const IkResult r = SolveIk(model, {&target, 1}, model.HomeConfiguration(), options);
    if (r.converged) ++converged;
    EXPECT_TRUE((r.z.array() >= model.lower().array()).all());
    EXPECT_TRUE((r.z.array() <= model.upper().array()).all());
    EXPECT_EQ(r.z.head<3>(), Eigen::Vector3d::Zero());  // base was held fixed
  }
  EXPECT_GE(converged, 95) << converged << "/" << kTrials;
}

TEST(IkTest, RejectsBadInput) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  IkTarget target{model.arm("left").tcp, core::SE3()};
  EXPECT_THROW(SolveIk(model, {&target, 1}, Eigen::VectorXd::Zero(3)), Error);
  Eigen::VectorXd z = model.HomeConfiguration();
  z[4] = std::nan("");
  EXPECT_THROW(SolveIk(model, {&target, 1}, z), Error);
  target.X_WT = core::SE3::Translation(Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_THROW(SolveIk(model, {&target, 1}, model.HomeConfiguration()), Error);
}

TEST(IkTest, ReportsUnreachableTargets) {
  const Model model = Model::LoadMjcf(testing::BundledRobotPath());
  const IkTarget target{model.arm("left").tcp, core::SE3::Translation({4.0, 0, 1.0}), 1.0, 0.0};
  IkOptions options;
  options.free = ArmOnly(model, "left");
  const IkResult r = SolveIk(model, {&target, 1}, model.HomeConfiguration(), options);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error, 2.0);
  EXPECT_NE(r.message.find("did not converge"), std::string::npos);
}

}  // namespace
}  // namespace saki::robot
