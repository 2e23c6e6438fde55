#include "wholebody/problem.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/assets.h"
#include "testing/allocation_counter.h"
#include "testing/bundled.h"
#include "wholebody/solver.h"

namespace saki::wholebody {
namespace {

using Eigen::Vector3d;

// A problem with every term active somewhere: left-arm TCP, object and approach-guide goals of 1 to
// 3 points, spheres near a
// box and near each other, the body boxes, the view and fast base motion.
Problem EveryTerm(int K, std::uint64_t seed, double base_step = 0.3) {
  const robot::Model& model = testing::BundledRobot();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<> u(-1, 1);
  Problem P;
  P.model = &model;
  P.dofs = {0, 1, 2};
  const int first = model.arm("left").first_index;
  for (int i = 0; i < 7; ++i) P.dofs.push_back(first + i);
  P.posture = model.HomeConfiguration();
  for (int k = 0; k < K; ++k) {
    Eigen::VectorXd z = model.HomeConfiguration(
        core::SE2(base_step * k + 0.05 * u(rng), 0.1 * u(rng), 0.2 * u(rng)));
    for (int i = 3; i < model.nz(); ++i) z[i] += 0.3 * u(rng);
    z = z.cwiseMax(model.lower()).cwiseMin(model.upper());
    P.z_init.push_back(z);
    P.t.push_back(0.1 * k);
  }
  P.fixed_prefix = 1;
  const auto tcp = model.arm("left").tcp;
  for (int k = 0; k < K; ++k) {
    FrameGoal g;
    g.sample = k;
    g.frame = tcp;
    g.count = 1 + k % 3;
    const core::SE3 X = model.Pose(tcp, P.z_init[k]);
    for (int p = 0; p < g.count; ++p) {
      g.in_frame[p] = 0.1 * Vector3d(u(rng), u(rng), u(rng));
      g.target[p] = X * g.in_frame[p] + 0.05 * Vector3d(u(rng), u(rng), u(rng));
    }
    g.term = k % 3 == 2 ? Term::kApproachGuide : k % 2 ? Term::kObject : Term::kTcp;
    P.goals.push_back(g);
  }
  auto sphere = [&](const char* body, double r, int group) {
    P.spheres.push_back(
        {model.frame(body, robot::FrameKind::kBody), Vector3d(0.01, 0.02, 0.03), r, group, body});
  };
  sphere("left_link3", 0.06, Problem::kGroupLeftArm);
  sphere("left_link5", 0.05, Problem::kGroupLeftArm);
  sphere("left_gripper", 0.07, Problem::kGroupLeftGripper);
  sphere("right_link3", 0.06, Problem::kGroupRightArm);
  sphere("base", 0.3, Problem::kGroupBody);
  // A box right at the left elbow of sample 2 (inside it) and one grazing it.
  const Vector3d elbow = model.Pose(P.spheres[0].body, P.z_init[2]) * P.spheres[0].center;
  P.obstacles.push_back(
      {core::SE3(core::SO3::RotZ(0.3), elbow + Vector3d(0.02, 0, 0)), {0.1, 0.1, 0.1}, "inside"});
  P.obstacles.push_back(
      {core::SE3::Translation(elbow + Vector3d(0, 0, 0.2)), {0.1, 0.1, 0.05}, "near"});
  P.body_boxes.push_back({core::SE3::Translation({0.12, 0, 0.78}), {0.09, 0.09, 0.44}, "torso"});
  P.self_pairs.push_back({0, 3});
  P.self_pairs.push_back({1, 3});
  P.view = ViewGoal{0, K - 1, model.frame("head_left", robot::FrameKind::kCamera),
                    Vector3d(3, 1, 0.5), 0.1};
  P.clearance_margin = 0.3;  // wide, so that many pairs are active
  P.weights.base_velocity_limit = 5.0;
  // A source path a little off the initial one, weighed from sample 1 on (every row).
  Continuity c;
  for (int k = 0; k < K; ++k) {
    Eigen::VectorXd z = P.z_init[k];
    for (int i = 0; i < model.nz(); ++i) z[i] += 0.02 * u(rng);
    c.reference.push_back(z);
  }
  c.first = 1;
  c.last = K - 2;
  c.weight = 3.0;
  P.continuity = std::move(c);
  return P;
}

TEST(ProblemTest, AnalyticJacobianMatchesFiniteDifferences) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Problem P = EveryTerm(6, seed);
    Evaluator e(P);
    const Eigen::VectorXd x = e.Pack(P.z_init);
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    e.DenseResidual(x, &r, &J);
    // Every term contributes rows and some are active.
    std::array<double, kTermCount> terms;
    e.Evaluate(x, &terms);
    for (int t = 0; t < kTermCount; ++t) {
      EXPECT_GT(terms[t], 0.0) << "term " << TermName(static_cast<Term>(t)) << " inactive (seed "
                               << seed << ")";
    }
    const double h = 1e-6;
    Eigen::MatrixXd J_fd(r.size(), x.size());
    for (int j = 0; j < x.size(); ++j) {
      Eigen::VectorXd xp = x, xm = x, rp, rm;
      Eigen::MatrixXd dummy;
      xp[j] += h;
      xm[j] -= h;
      e.DenseResidual(xp, &rp, &dummy);
      e.DenseResidual(xm, &rm, &dummy);
      ASSERT_EQ(rp.size(), r.size());
      J_fd.col(j) = (rp - rm) / (2 * h);
    }
    // Hinge terms have kinks; a row is compared where it is smooth (active on both sides or
    // neither).
    double worst = 0;
    for (int i = 0; i < r.size(); ++i)
      worst = std::max(worst, (J.row(i) - J_fd.row(i)).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 1e-6) << "seed " << seed;
  }
}

// Spheres that no optimised arm joint moves (the idle arm's, the body's) are carried by the base
// pose from centres computed once per sample; posed by the kinematics instead (the idle arm's
// joints optimised, at their z_init values) they give the same clearance cost wherever the base
// goes.
TEST(ProblemTest, SpheresRigidInTheBaseFollowTheBase) {
  Problem P = EveryTerm(8, 11);
  const robot::Model& model = *P.model;
  // A box inside the margin of the idle right arm's elbow at sample 4.
  const Vector3d elbow = model.Pose(P.spheres[3].body, P.z_init[4]) * P.spheres[3].center;
  P.obstacles.push_back(
      {core::SE3::Translation(elbow + Vector3d(0.05, 0, 0)), {0.1, 0.1, 0.1}, "right"});
  Problem Q = P;
  const int right = model.arm("right").first_index;
  for (int i = 0; i < 7; ++i) Q.dofs.push_back(right + i);
  std::sort(Q.dofs.begin(), Q.dofs.end());
  Evaluator rigid(P), posed(Q);
  std::mt19937 rng(3);
  std::uniform_real_distribution<> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Eigen::VectorXd> z = P.z_init;
    for (Eigen::VectorXd& zk : z) {
      zk[0] += 0.05 * u(rng);
      zk[1] += 0.05 * u(rng);
      zk[2] += 0.1 * u(rng);
    }
    std::array<double, kTermCount> a, b;
    rigid.Evaluate(rigid.Pack(z), &a);
    posed.Evaluate(posed.Pack(z), &b);
    const int clearance = static_cast<int>(Term::kClearance);
    EXPECT_GT(b[clearance], 0.0);
    EXPECT_NEAR(a[clearance], b[clearance], 1e-9 * std::max(1.0, b[clearance])) << trial;
  }
}

TEST(ProblemTest, NormalEquationsAreJtJAndJtr) {
  Problem P = EveryTerm(7, 3);
  P.fixed_prefix = 2;
  Evaluator e(P);
  const Eigen::VectorXd x = e.Pack(P.z_init);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  e.DenseResidual(x, &r, &J);
  const int n = P.n(), K = P.K();
  std::vector<Eigen::MatrixXd> H(e.num_blocks(), Eigen::MatrixXd::Zero(n, n));
  Eigen::VectorXd g(K * n);
  std::array<double, kTermCount> terms;
  const double cost = e.Evaluate(x, &terms, &H, &g);
  EXPECT_NEAR(cost, 0.5 * r.squaredNorm(), 1e-9 * cost);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::VectorXd Jtr = J.transpose() * r;
  for (int k = P.fixed_prefix; k < K; ++k) {
    EXPECT_LT((g.segment(k * n, n) - Jtr.segment(k * n, n)).norm(), 1e-9 * (1 + Jtr.norm()));
    for (int d = 0; d <= 2 && k + d < K; ++d) {
      Eigen::MatrixXd block = H[Evaluator::BlockIndex(k + d, k)];
      const Eigen::MatrixXd dense = JtJ.block((k + d) * n, k * n, n, n);
      if (d == 0) {  // lower triangle only
        block = block.triangularView<Eigen::Lower>();
        block += block.transpose().eval();
        block.diagonal() /= 2;
      }
      EXPECT_LT((block - dense).norm(), 1e-9 * (1 + dense.norm()))
          << "block (" << k + d << ", " << k << ")";
    }
    if (k + 3 < K) {
      EXPECT_EQ(JtJ.block((k + 3) * n, k * n, n, n).norm(), 0.0) << "bandwidth exceeds two blocks";
    }
  }
}

// An evaluation split in two halves (the second on the worker thread when it is free) gives the
// cost, terms, JᵀJ and Jᵀr of the whole one to rounding, and the same numbers every time,
// whoever computed the second half (the first call usually finds the worker asleep and computes
// both halves itself, the next ones hand the second over).
TEST(ProblemTest, SplitEvaluationsMatchTheWholeOne) {
  Problem P = EveryTerm(48, 5, 0.05);
  P.fixed_prefix = 3;
  Evaluator whole(P), split(P);
  split.SplitEvaluations(true);
  const Eigen::VectorXd x = whole.Pack(P.z_init);
  const int n = P.n(), K = P.K();
  auto zero_blocks = [&] {
    return std::vector<Eigen::MatrixXd>(whole.num_blocks(), Eigen::MatrixXd::Zero(n, n));
  };
  std::vector<Eigen::MatrixXd> H = zero_blocks();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(K * n);
  std::array<double, kTermCount> terms;
  const double cost = whole.Evaluate(x, &terms, &H, &g);
  std::vector<Eigen::MatrixXd> first_H;
  Eigen::VectorXd first_g;
  double first_cost = 0;
  for (int call = 0; call < 4; ++call) {
    std::vector<Eigen::MatrixXd> Hs = zero_blocks();
    Eigen::VectorXd gs = Eigen::VectorXd::Zero(K * n);
    std::array<double, kTermCount> split_terms;
    const double split_cost = split.Evaluate(x, &split_terms, &Hs, &gs);
    EXPECT_NEAR(split_cost, cost, 1e-12 * cost);
    for (int t = 0; t < kTermCount; ++t) EXPECT_NEAR(split_terms[t], terms[t], 1e-12 * cost);
    EXPECT_LT((gs - g).norm(), 1e-12 * (1 + g.norm()));
    for (int b = 3 * P.fixed_prefix; b < whole.num_blocks(); ++b) {
      EXPECT_LT((Hs[b] - H[b]).norm(), 1e-12 * (1 + H[b].norm())) << "block " << b;
    }
    std::array<double, kTermCount> cost_terms;
    EXPECT_EQ(split.Evaluate(x, &cost_terms), split_cost);
    if (call == 0) {
      first_H = Hs;
      first_g = gs;
      first_cost = split_cost;
      continue;
    }
    EXPECT_EQ(split_cost, first_cost) << "call " << call;
    EXPECT_EQ(gs, first_g) << "call " << call;
    for (int b = 0; b < whole.num_blocks(); ++b) EXPECT_EQ(Hs[b], first_H[b]) << "block " << b;
  }
}

// The window rows (what the Ceres peer solves) partition the residual: their cost is the cost,
// their Jacobians assemble the gradient.
TEST(ProblemTest, WindowsPartitionTheResidual) {
  Problem P = EveryTerm(7, 3);
  P.fixed_prefix = 2;
  Evaluator e(P);
  const int n = P.n(), K = P.K();
  Eigen::VectorXd x = e.Pack(P.z_init);
  std::vector<Eigen::MatrixXd> H(e.num_blocks(), Eigen::MatrixXd::Zero(n, n));
  Eigen::VectorXd g(K * n);
  std::array<double, kTermCount> terms;
  const double cost = e.Evaluate(x, &terms, &H, &g);
  double window_cost = 0;
  Eigen::VectorXd window_g = Eigen::VectorXd::Zero(K * n);
  for (int k = 0; k < K; ++k) {
    const int rows = e.WindowRows(k), first = std::max(0, k - 2), blocks = k - first + 1;
    std::vector<const double*> params;
    std::vector<std::vector<double>> jac(blocks, std::vector<double>(rows * n, -7.0));
    std::vector<double*> jac_ptr;
    for (int j = 0; j < blocks; ++j) {
      params.push_back(x.data() + (first + j) * n);
      jac_ptr.push_back(jac[j].data());
    }
    std::vector<double> r(rows, -7.0);
    e.EvaluateWindow(k, params.data(), r.data(), jac_ptr.data());
    for (int i = 0; i < rows; ++i) {
      window_cost += 0.5 * r[i] * r[i];
      for (int j = 0; j < blocks; ++j) {
        for (int c = 0; c < n; ++c) window_g[(first + j) * n + c] += jac[j][i * n + c] * r[i];
      }
    }
  }
  EXPECT_NEAR(window_cost, cost, 1e-12 * cost);
  for (int k = P.fixed_prefix; k < K; ++k) {
    EXPECT_LT((window_g.segment(k * n, n) - g.segment(k * n, n)).norm(), 1e-9 * (1 + g.norm()))
        << "sample " << k;
  }
}

// n = 10 and 17 (one arm, both arms) run the kernels fixed at compile time, 4 the general ones.
class BandedCholeskyTest : public ::testing::TestWithParam<int> {};

TEST_P(BandedCholeskyTest, SolvesLikeADenseFactorisation) {
  std::mt19937_64 rng(2);
  std::normal_distribution<> nd;
  const int K = 9, n = GetParam();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K * n, K * n);
  for (int i = 0; i < K * n; ++i) {
    for (int j = 0; j < K * n; ++j) {
      if (std::abs(i / n - j / n) <= 2) A(i, j) = nd(rng);
    }
  }
  Eigen::MatrixXd M = A * A.transpose();  // bandwidth 4 blocks: keep only two by construction
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(K * n, K * n);
  for (int i = 0; i < K * n; ++i) {
    for (int j = 0; j < K * n; ++j) {
      if (std::abs(i / n - j / n) <= 2) H(i, j) = M(i, j);
    }
  }
  H += 50 * Eigen::MatrixXd::Identity(K * n, K * n);
  std::vector<Eigen::MatrixXd> blocks(3 * K, Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k < K; ++k) {
    for (int d = 0; d <= 2 && k + d < K; ++d)
      blocks[Evaluator::BlockIndex(k + d, k)] = H.block((k + d) * n, k * n, n, n);
  }
  const Eigen::VectorXd b = Eigen::VectorXd::Random(K * n);
  BandedCholesky chol(K, n);
  ASSERT_TRUE(chol.Factor(&blocks));
  Eigen::VectorXd x = b;
  chol.Solve(blocks, &x);
  EXPECT_LT((H * x - b).norm(), 1e-10 * b.norm());
}

// A random symmetric positive-definite matrix with two sub-diagonals of n × n blocks, as blocks.
Eigen::MatrixXd RandomBanded(int K, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<> nd;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(K * n, K * n);
  for (int i = 0; i < K * n; ++i) {
    for (int j = 0; j < K * n; ++j) {
      if (std::abs(i / n - j / n) <= 1) A(i, j) = nd(rng);
    }
  }
  return A * A.transpose() + 5 * Eigen::MatrixXd::Identity(K * n, K * n);
}
std::vector<Eigen::MatrixXd> LowerBlocks(const Eigen::MatrixXd& H, int K, int n) {
  std::vector<Eigen::MatrixXd> blocks(3 * K, Eigen::MatrixXd::Zero(n, n));
  for (int k = 0; k < K; ++k) {
    for (int d = 0; d <= 2 && k + d < K; ++d)
      blocks[Evaluator::BlockIndex(k + d, k)] = H.block((k + d) * n, k * n, n, n);
  }
  return blocks;
}

// The solver refactors only the columns from the first sample with a new hold: a change to the
// trailing part, refactored from its first column, solves like the whole matrix factored anew.
TEST_P(BandedCholeskyTest, RefactorsTheTrailingPartFromAColumn) {
  const int K = 9, n = GetParam(), first = 4;
  const Eigen::MatrixXd H = RandomBanded(K, n, 3);
  Eigen::MatrixXd changed = H;
  changed.bottomRightCorner((K - first) * n, (K - first) * n) +=
      2 * Eigen::MatrixXd::Identity((K - first) * n, (K - first) * n);
  std::vector<Eigen::MatrixXd> blocks = LowerBlocks(H, K, n);
  BandedCholesky chol(K, n);
  ASSERT_TRUE(chol.Factor(&blocks));
  const std::vector<Eigen::MatrixXd> fresh = LowerBlocks(changed, K, n);
  for (int k = first; k < K; ++k) {
    for (int d = 0; d <= 2 && k + d < K; ++d) {
      const int b = Evaluator::BlockIndex(k + d, k);
      blocks[b] = fresh[b];
    }
  }
  ASSERT_TRUE(chol.Factor(&blocks, first));
  const Eigen::VectorXd b = Eigen::VectorXd::Random(K * n);
  Eigen::VectorXd x = b;
  chol.Solve(blocks, &x);
  EXPECT_LT((changed * x - b).norm(), 1e-10 * b.norm());
}

TEST_P(BandedCholeskyTest, ReportsAMatrixThatIsNotPositiveDefinite) {
  const int K = 6, n = GetParam();
  Eigen::MatrixXd H = RandomBanded(K, n, 4);
  H(3 * n + n / 2, 3 * n + n / 2) = -1.0;
  std::vector<Eigen::MatrixXd> blocks = LowerBlocks(H, K, n);
  BandedCholesky chol(K, n);
  EXPECT_FALSE(chol.Factor(&blocks));
  H(3 * n + n / 2, 3 * n + n / 2) = std::numeric_limits<double>::quiet_NaN();
  blocks = LowerBlocks(H, K, n);
  EXPECT_FALSE(chol.Factor(&blocks));
}
INSTANTIATE_TEST_SUITE_P(BlockSizes, BandedCholeskyTest, ::testing::Values(4, 10, 17));

TEST(BandedSolverTest, ReachesGoalsRespectsBoundsAndKeepsFixedSamples) {
  Problem P = EveryTerm(12, 4, 0.05);  // the base at 0.5 m/s: within its limits
  P.obstacles.clear();
  P.self_pairs.clear();
  P.view.reset();
  P.clearance_margin = 0.03;
  P.fixed_prefix = 3;
  BandedSolver solver(P);
  Eigen::VectorXd x = solver.evaluator().Pack(P.z_init);
  const Eigen::VectorXd x0 = x;
  const SolverReport report = solver.Solve(&x);
  EXPECT_TRUE(report.converged) << report.reason << " after " << report.iterations
                                << " iterations, cost " << report.initial_cost << " -> "
                                << report.final_cost;
  EXPECT_LT(report.final_cost, report.initial_cost);
  std::printf("solve: %d iterations, %.3f ms, cost %g -> %g (%s)\n", report.iterations,
              1e3 * report.seconds, report.initial_cost, report.final_cost, report.reason.c_str());
  const int n = P.n();
  for (int j = 0; j < P.fixed_prefix * n; ++j) EXPECT_EQ(x[j], x0[j]);
  for (int j = 0; j < x.size(); ++j) {
    EXPECT_GE(x[j], solver.lower()[j]);
    EXPECT_LE(x[j], solver.upper()[j]);
  }
}

// A long problem whose solve splits its evaluations factors from both ends at once (top and
// bottom halves, then the separator): the steps are the plain factorization's up to rounding,
// with variables held on their bounds (the base's far targets pull the arm's joints onto them).
// n = 10 (the base and one arm: the kernels fixed at compile time) and 7 (the arm alone, the
// base held where it is: the general kernels).
class TwoEndedTest : public ::testing::TestWithParam<bool> {};

TEST_P(TwoEndedTest, FactorizationStepsLikeThePlainOne) {
  Problem P = EveryTerm(60, 6, 0.35);
  if (!GetParam()) P.dofs.erase(P.dofs.begin(), P.dofs.begin() + 3);
  BandedSolver two_ended(P), plain(P);
  const Eigen::VectorXd x0 = two_ended.evaluator().Pack(P.z_init);
  SolverOptions o;
  o.max_iterations = 5;
  o.function_tolerance = o.gradient_tolerance = o.step_tolerance = 0;
  Eigen::VectorXd a = x0, b = x0;
  const SolverReport ra = two_ended.Solve(&a, o);
  o.parallel = false;
  const SolverReport rb = plain.Solve(&b, o);
  EXPECT_EQ(ra.iterations, 5);
  EXPECT_EQ(rb.iterations, 5);
  EXPECT_EQ(ra.factorizations, rb.factorizations);
  EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-9 * rb.final_cost);
  EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), 1e-8);
  int on_bounds = 0;
  for (int j = P.fixed_prefix * P.n(); j < a.size(); ++j) {
    on_bounds += a[j] == two_ended.lower()[j] || a[j] == two_ended.upper()[j];
  }
  std::printf(
      "two-ended against plain: %d rounds of factorization, %d variables on bounds, "
      "largest difference %.2e\n",
      ra.factorizations, on_bounds, (a - b).lpNorm<Eigen::Infinity>());
  EXPECT_GT(on_bounds, 0);
  EXPECT_GT(ra.factorizations, ra.iterations);  // some steps put variables on bounds
}
INSTANTIATE_TEST_SUITE_P(BandedSolverTest, TwoEndedTest, ::testing::Values(true, false),
                         [](const auto& p) { return p.param ? "WithBase" : "ArmOnly"; });

// K = 48: long enough for split evaluations (with more than two iterations; the first such solve
// allocates the helper evaluator and starts the worker thread).
class AllocationTest : public ::testing::TestWithParam<int> {};

TEST_P(AllocationTest, AllocationFreeIterations) {
  Problem P = EveryTerm(GetParam(), 5);
  BandedSolver solver(P);
  const Eigen::VectorXd x0 = solver.evaluator().Pack(P.z_init);
  // The allocations of a solve do not depend on how many iterations it runs.
  auto allocations = [&](int iterations) {
    Eigen::VectorXd x = x0;
    SolverOptions o;
    o.max_iterations = iterations;
    o.function_tolerance = 0;
    o.gradient_tolerance = 0;
    o.step_tolerance = 0;
    const long before = saki::testing::AllocationCount();
    const SolverReport r = solver.Solve(&x, o);
    const long used = saki::testing::AllocationCount() - before;
    EXPECT_EQ(r.iterations, iterations) << r.reason;
    return used;
  };
  allocations(3);
  const long few = allocations(3), many = allocations(15);
  EXPECT_EQ(allocations(1), few);
  EXPECT_EQ(few, many);
  EXPECT_LE(many, 2);  // the report's message at most
}
INSTANTIATE_TEST_SUITE_P(BandedSolverTest, AllocationTest, ::testing::Values(20, 48));

}  // namespace
}  // namespace saki::wholebody
