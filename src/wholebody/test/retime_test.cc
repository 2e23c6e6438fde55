#include "wholebody/retime.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace saki::wholebody {
namespace {

using Eigen::VectorXd;

struct RandomPath {
  std::vector<VectorXd> q;
  VectorXd vmax, amax, v0;
  bool smooth = false;
};

RandomPath MakeRandomPath(std::mt19937_64& rng, bool moving) {
  std::uniform_real_distribution<> u(0, 1);
  std::normal_distribution<> nd;
  RandomPath p;
  const int D = 1 + static_cast<int>(u(rng) * 17);
  const int N = 2 + static_cast<int>(u(rng) * 60);
  p.vmax = VectorXd(D);
  p.amax = VectorXd(D);
  for (int j = 0; j < D; ++j) {
    p.vmax[j] = 0.2 + 2.5 * u(rng);
    p.amax[j] = 0.5 + 8 * u(rng);
  }
  p.smooth = u(rng) < 0.5;
  if (p.smooth) {  // smooth: a few sinusoids per coordinate, sampled at N points
    VectorXd amp(D), freq(D), phase(D);
    for (int j = 0; j < D; ++j)
      amp[j] = 1.5 * u(rng), freq[j] = 0.5 + 2 * u(rng), phase[j] = 6.28 * u(rng);
    for (int i = 0; i < N; ++i) {
      VectorXd x(D);
      for (int j = 0; j < D; ++j) x[j] = amp[j] * std::sin(freq[j] * 6.28 * i / N + phase[j]);
      p.q.push_back(x);
    }
  }
  // Or a random walk with momentum, sometimes with sharp corners and repeats.
  VectorXd x = VectorXd::Zero(D), step = VectorXd::Zero(D);
  const double scale = 0.2 * u(rng) + 1e-3;
  for (int i = 0; i < N && static_cast<int>(p.q.size()) < N; ++i) {
    p.q.push_back(x);
    VectorXd kick(D);
    for (int j = 0; j < D; ++j) kick[j] = nd(rng);
    step = (u(rng) < 0.1 ? 0.0 : 0.8) * step + scale * kick;
    if (u(rng) < 0.03) step.setZero();  // a repeated waypoint
    x += step;
  }
  p.v0 = VectorXd::Zero(D);
  if (moving) {
    for (int j = 0; j < D; ++j) p.v0[j] = p.vmax[j] * (2 * u(rng) - 1);
  }
  return p;
}

TEST(RetimeTest, TenThousandRandomPathsWithinEveryLimit) {
  std::mt19937_64 rng(42);
  double worst = 0, ratio_sum[2] = {0, 0}, ratio_max[2] = {0, 0};
  int compared[2] = {0, 0}, repaired = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const bool moving = trial % 2 == 1;
    const RandomPath p = MakeRandomPath(rng, moving);
    const RetimeResult r = Retime(p.q, p.vmax, p.amax, p.v0);
    ASSERT_EQ(r.t.size(), p.q.size());
    EXPECT_EQ(r.t[0], 0.0);
    for (std::size_t i = 1; i < r.t.size(); ++i) ASSERT_GT(r.t[i], r.t[i - 1]) << "trial " << trial;
    EXPECT_EQ(r.velocity.front(), p.v0);
    EXPECT_TRUE(r.velocity.back().isZero(0.0));
    const double ratio = LimitRatio(p.q, r, p.vmax, p.amax);
    worst = std::max(worst, ratio);
    EXPECT_LE(ratio, 1.0 + 1e-9) << "trial " << trial;
    repaired += r.repair_passes > 0;
    if (trial % 20 == 0) {
      const double T_opt = TimeOptimalDuration(p.q, p.vmax, p.amax, p.v0);
      if (T_opt > 1e-6) {
        const double q = r.t.back() / T_opt;
        ratio_sum[p.smooth] += q;
        ratio_max[p.smooth] = std::max(ratio_max[p.smooth], q);
        ++compared[p.smooth];
      }
    }
  }
  std::printf(
      "retime: worst limit ratio %.12f; %d of 10000 needed repair; duration / fine-grid "
      "time-optimal: smooth paths mean %.3f, max %.3f (%d); random walks mean %.3f, max "
      "%.3f (%d)\n",
      worst, repaired, ratio_sum[1] / compared[1], ratio_max[1], compared[1],
      ratio_sum[0] / compared[0], ratio_max[0], compared[0]);
}

TEST(RetimeTest, StraightLineMatchesTheBangBangOptimum) {
  // One coordinate, 1 m at v ≤ 1, a ≤ 2 from rest to rest: 0.5 s up, 0.5 s cruise, 0.5 s down.
  std::vector<VectorXd> q;
  for (int i = 0; i <= 200; ++i) q.push_back(VectorXd::Constant(1, i / 200.0));
  const RetimeResult r =
      Retime(q, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, 2.0), VectorXd::Zero(1));
  const double T = TimeOptimalDuration(q, VectorXd::Constant(1, 1.0), VectorXd::Constant(1, 2.0),
                                       VectorXd::Zero(1));
  std::printf("straight line: retimed %.4f s, fine-grid optimum %.4f s, analytic 1.5 s\n",
              r.t.back(), T);
  EXPECT_NEAR(T, 1.5, 0.02);
  EXPECT_NEAR(r.t.back(), 1.5, 0.08);
}

// A moving start the path can absorb stays on it; one it cannot (4 cm of path ahead, a stopping
// distance of 0.4 m) is reported as the first segment's excursion, with the coordinate.
TEST(RetimeTest, AStartVelocityThePathCannotAbsorbIsReported) {
  const VectorXd vmax = VectorXd::Constant(2, 1.0), amax = VectorXd::Constant(2, 1.0);
  std::vector<VectorXd> long_path, short_path;
  for (int i = 0; i <= 40; ++i) long_path.push_back(Eigen::Vector2d(0.05 * i, 0.0));
  for (int i = 0; i <= 2; ++i) short_path.push_back(Eigen::Vector2d(0.0, 0.02 * i));
  const RetimeResult rest = Retime(long_path, vmax, amax, VectorXd::Zero(2));
  EXPECT_EQ(rest.start_excursion, 0.0);
  EXPECT_EQ(rest.start_excursion_coordinate, -1);
  const RetimeResult moving = Retime(long_path, vmax, amax, Eigen::Vector2d(0.6, 0.0));
  EXPECT_LT(moving.start_excursion, 1e-9);
  EXPECT_LE(LimitRatio(long_path, moving, vmax, amax), 1.0 + 1e-9);
  const RetimeResult fast = Retime(short_path, vmax, amax, Eigen::Vector2d(0.0, 0.9));
  std::printf("0.9 m/s into 4 cm of path: the first segment passes %.3f m beyond the next sample\n",
              fast.start_excursion);
  EXPECT_EQ(fast.start_excursion_coordinate, 1);
  EXPECT_GT(fast.start_excursion, 0.1);
}

TEST(RetimeTest, ErrorsNameTheProblem) {
  const std::vector<VectorXd> q = {VectorXd::Zero(2), VectorXd::Ones(2)};
  EXPECT_THAT([&] { Retime({q[0]}, VectorXd::Ones(2), VectorXd::Ones(2), VectorXd::Zero(2)); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("at least two waypoints")));
  EXPECT_THAT([&] { Retime(q, VectorXd::Ones(2), VectorXd::Zero(2), VectorXd::Zero(2)); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("limits must be positive")));
  EXPECT_THAT([&] { Retime(q, VectorXd::Ones(2), VectorXd::Ones(2), VectorXd::Constant(2, 3.0)); },
              ::testing::ThrowsMessage<Error>(
                  ::testing::HasSubstr("start velocity 3.000000 of coordinate 0 exceeds")));
  EXPECT_THAT(
      [&] { Retime(q, VectorXd::Ones(2), VectorXd::Ones(2), VectorXd::Zero(2), 0.5); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("start_allowance 0.500000 must be")));
}

// From a moving start the first segment may use `start_allowance` × the acceleration limit, the
// rest of the plan stays within the limit itself; with an allowance of 1 everything does.
TEST(RetimeTest, TheFirstSegmentMayUseTheStartAllowance) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<> u(-1, 1);
  const int D = 4;
  const VectorXd vmax = VectorXd::Constant(D, 1.0), amax = VectorXd::Constant(D, 2.0);
  int used = 0;
  for (int trial = 0; trial < 500; ++trial) {
    auto random = [&] { return VectorXd(VectorXd::NullaryExpr(D, [&] { return u(rng); })); };
    std::vector<VectorXd> q(6, VectorXd::Zero(D));
    for (int i = 1; i < 6; ++i) q[i] = q[i - 1] + 0.2 * random();
    const VectorXd v0 = 0.8 * (q[1] - q[0]).normalized() + 0.1 * random();
    const RetimeResult r = Retime(q, vmax, amax, v0.cwiseMax(-0.9).cwiseMin(0.9), 1.25);
    for (std::size_t i = 0; i + 1 < q.size(); ++i) {
      const double h = r.t[i + 1] - r.t[i];
      const VectorXd d = q[i + 1] - q[i];
      const VectorXd a0 = (6 * d - 4 * h * r.velocity[i] - 2 * h * r.velocity[i + 1]) / (h * h);
      const VectorXd a1 = (-6 * d + 2 * h * r.velocity[i] + 4 * h * r.velocity[i + 1]) / (h * h);
      const double ratio = std::max(a0.cwiseAbs().maxCoeff(), a1.cwiseAbs().maxCoeff()) / 2.0;
      ASSERT_LE(ratio, (i == 0 ? 1.25 : 1.0) * (1 + 1e-9)) << "trial " << trial << " segment " << i;
      used += i == 0 && ratio > 1 + 1e-9;
    }
  }
  std::printf("first segments beyond the limit itself: %d of 500\n", used);
}

}  // namespace
}  // namespace saki::wholebody
