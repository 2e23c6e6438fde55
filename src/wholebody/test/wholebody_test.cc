#include "wholebody/wholebody.h"
#include "wholebody/collision.h"
#include "wholebody/plan_file.h"
#include "wholebody/reachable.h"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "assembly/assembly.h"
#include "core/assets.h"
#include "core/error.h"
#include "grounding/compile.h"
#include "skill/object_model.h"
#include "testing/bundled.h"

namespace saki::wholebody {
namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

struct Task {
  scene::Scene scene;
  grounding::Targets targets;
};

// The bundled scene `name` with its goal, skills and object models; `edit` may move its entities
// before the targets are compiled.
Task Compile(const std::string& name, const std::function<void(scene::Scene&)>& edit = {}) {
  Task task;
  task.scene = scene::LoadScene(core::AssetPath("scenes/" + name + ".scene.json"));
  if (edit) edit(task.scene);
  const assembly::Sequence seq = assembly::Assemble(
      task.scene, assembly::LoadGoal(core::AssetPath("goals/" + name + ".goal.json")),
      assembly::LoadSkillDirectory(core::AssetPath("skills")));
  task.targets = grounding::CompileSequence(seq, task.scene,
                                            skill::LoadObjectModels(core::AssetPath("objects")));
  return task;
}

void Print(const InvocationPlan& p) {
  const Summary& s = p.summary;
  std::printf(
      "  %-14s %s  it %3d  cost %.4g  pos %.2e m @%d  ang %.2e rad @%d  pen %.3f  yaw %.2f  "
      "%.2f ms  duration %.2f s (%s)%s pace x%.2f %s\n",
      StatusName(s.status), s.message.c_str(), s.iterations, s.total_cost, s.max_position_error,
      s.max_position_sample, s.max_angle_error, s.max_angle_sample, s.max_penetration, s.base_yaw,
      1e3 * s.seconds, p.plan.duration(), s.solver_reason.c_str(), s.guided ? "" : " unguided",
      s.time_scale, s.max_penetration_what.c_str());
  for (int i = 0; i < kTermCount; ++i) {
    if (s.cost[i] > 0) std::printf("      %-20s %.4g\n", TermName(static_cast<Term>(i)), s.cost[i]);
  }
}

// The bundled tasks' rigid transports (can, tape, pour), chained from the home posture: every
// target within tolerance, nothing in collision, bounds kept, the plan within the limits.
TEST(SolveTest, BundledTransportsAreSolved) {
  const robot::Model& model = testing::BundledRobot();
  for (const char* name : {"l1", "s4", "s5", "tape_local"}) {
    const Task task = Compile(name);
    VectorXd z = model.HomeConfiguration();
    std::printf("%s\n", name);
    for (const grounding::InvocationTargets& t : task.targets.invocations) {
      const InvocationPlan p = Solve(model, t, task.scene, z);
      std::printf("  %s", t.invocation.c_str());
      Print(p);
      if (t.kind != grounding::TargetKind::kRigidTransport) continue;  // see docs/wholebody.md
      EXPECT_EQ(p.summary.status, Status::kOk)
          << name << " " << t.invocation << ": " << p.summary.message;
      for (const VectorXd& zk : p.z) {
        EXPECT_TRUE((zk.array() >= model.lower().array()).all() &&
                    (zk.array() <= model.upper().array()).all());
      }
      EXPECT_EQ(p.z.front(), z);  // the start is kept exactly
      p.plan.Validate(model.nz(), static_cast<int>(model.arms().size()));
      z = p.z.back();
    }
  }
}

// The first invocation of a bundled task solved from home at the first heading, with the default
// options and with `change` applied; prints the two solves' cost and work.
struct BothWays {
  InvocationPlan with, without;
};
BothWays SolveFirstInvocationBothWays(const char* name,
                                      const std::function<void(SolveOptions&)>& change) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile(name);
  SolveOptions options;
  options.yaw_offsets = {0.0};
  const grounding::InvocationTargets& t = task.targets.invocations.front();
  BothWays r;
  r.with = Solve(model, t, task.scene, model.HomeConfiguration(), options);
  change(options);
  r.without = Solve(model, t, task.scene, model.HomeConfiguration(), options);
  const Summary &a = r.with.summary, &b = r.without.summary;
  std::printf("  %-10s cost %.6f / %.6f, %d / %d factorizations, %d / %d evaluations (%s)\n", name,
              a.total_cost, b.total_cost, a.factorizations, b.factorizations,
              a.cost_evaluations + a.jacobian_evaluations,
              b.cost_evaluations + b.jacobian_evaluations, a.solver_reason.c_str());
  return r;
}

// Ending a solve when the parabola fitted along a second rejected step promises less than the
// function tolerance (SolverOptions::stop_on_fitted_decrease) saves that search's trials; on the
// bundled tasks' first invocations it ends where the search would have, or at most 1 % higher.
TEST(SolveTest, TheFittedDecreaseStopSavesTrialsNotTheAnswer) {
  int triggered = 0;
  for (const char* name : {"l1", "s4", "s5", "tape_local"}) {
    const auto [with, without] = SolveFirstInvocationBothWays(
        name, [](SolveOptions& o) { o.solver.stop_on_fitted_decrease = false; });
    EXPECT_LE(with.summary.total_cost, 1.01 * without.summary.total_cost) << name;
    EXPECT_EQ(with.summary.status, without.summary.status) << name;
    if (with.summary.solver_reason.starts_with("fitted")) {
      ++triggered;
      EXPECT_LT(with.summary.factorizations, without.summary.factorizations) << name;
    }
  }
  EXPECT_GT(triggered, 0);  // the rule is exercised
}

// Starting a path solve with the damping that two rejected trials would leave
// (SolveOptions::path_presumed_rejections) skips trials the seed's path nearly always has
// rejected: on the bundled tasks' first invocations the plans are the same (S4 and S5 bit for
// bit) or end as low (the local tape's lower: another first step), with fewer factorizations in
// all; a negative count is refused.
TEST(SolveTest, PresumedRejectionsSkipTrialsNotTheAnswer) {
  const robot::Model& model = testing::BundledRobot();
  int factorizations_with = 0, factorizations_without = 0;
  for (const char* name : {"l1", "s4", "s5", "tape_local"}) {
    const auto [with, without] =
        SolveFirstInvocationBothWays(name, [](SolveOptions& o) { o.path_presumed_rejections = 0; });
    EXPECT_EQ(with.summary.status, without.summary.status) << name;
    EXPECT_LE(with.summary.total_cost, 1.01 * without.summary.total_cost) << name;
    factorizations_with += with.summary.factorizations;
    factorizations_without += without.summary.factorizations;
    if (std::string(name) == "s4" || std::string(name) == "s5") {
      EXPECT_EQ(with.z, without.z) << name;
      EXPECT_LT(with.summary.factorizations, without.summary.factorizations) << name;
    }
  }
  EXPECT_LT(factorizations_with, factorizations_without);
  const Task s4 = Compile("s4");
  SolveOptions bad;
  bad.path_presumed_rejections = -1;
  EXPECT_THAT(
      [&] {
        Solve(model, s4.targets.invocations.front(), s4.scene, model.HomeConfiguration(), bad);
      },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("presumed_rejections -1")));
}

// 200 seeded reachable target sets, each solved from the default posture: < 1 mm and < 1° at
// every sample, bounds never violated.
TEST(SolveTest, ReachableTargetSetsAreMetFromTheDefaultPosture) {
  const robot::Model& model = testing::BundledRobot();
  double worst_position = 0, worst_angle = 0;
  int worst_iterations = 0;
  int bimanual = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    // Every fifth set moves both arms on the one time base (one configuration per sample).
    const bool both = seed % 5 == 0;
    bimanual += both;
    Reachable r = MakeReachable(testing::BundledRobot(), seed, 30, both);
    // Smoothness and posture trade against the goals only as much as the true path needs.
    r.problem.weights.posture = 0.002;
    r.problem.weights.velocity = 0.002;
    r.problem.weights.acceleration = 0.0005;
    r.problem.weights.base_motion = 0.002;
    SolverOptions options;
    SeedSequentially(&r.problem, options);  // from the default posture, as Solve does
    BandedSolver solver(r.problem);
    VectorXd x = solver.evaluator().Pack(r.problem.z_init);
    options.function_tolerance = 1e-8;
    options.max_iterations = 200;
    const SolverReport report = solver.Solve(&x, options);
    std::vector<VectorXd> z;
    solver.evaluator().Unpack(x, &z);
    InvocationProblem ip;
    ip.problem = r.problem;
    ip.progress.assign(r.problem.K(), 0.0);
    Summary summary;
    MeasureErrors(ip, z, &summary);
    worst_position = std::max(worst_position, summary.max_position_error);
    worst_angle = std::max(worst_angle, summary.max_angle_error);
    worst_iterations = std::max(worst_iterations, report.iterations);
    EXPECT_LT(summary.max_position_error, 1e-3) << "seed " << seed << ": " << report.reason;
    EXPECT_LT(summary.max_angle_error, 1.0 * std::numbers::pi / 180) << "seed " << seed;
    for (const VectorXd& zk : z) {
      ASSERT_TRUE((zk.array() >= model.lower().array()).all() &&
                  (zk.array() <= model.upper().array()).all())
          << "seed " << seed;
    }
  }
  std::printf(
      "200 reachable sets (%d bimanual): worst position error %.2e m, angle %.2e rad, %d "
      "iterations\n",
      bimanual, worst_position, worst_angle, worst_iterations);
}

// The bundled can disposal solved from home, and its destination shifted by `shift` from a
// boundary a third into the transfer (what the executive's replans revise): the targets
// retargeted, and in `scene` the bin moved with them (the executive replans in its estimator's
// scene, where the bin's new estimate moved the targets).
struct CanRevision {
  Task task;
  InvocationPlan source;
  grounding::RetargetResult revised;
  int boundary = 0;
  scene::Scene scene;  ///< the revised scene
};
// `along`: where the boundary lies, as a fraction of the target samples (during the transfer).
CanRevision ReviseCanDisposal(const Eigen::Vector2d& shift, const SolveOptions& options = {},
                              double along = 1.0 / 3) {
  const robot::Model& model = testing::BundledRobot();
  CanRevision r{Compile("s4"), {}, {}, 0, {}};
  const grounding::InvocationTargets& targets = r.task.targets.invocations.front();
  r.source = Solve(model, targets, r.task.scene, model.HomeConfiguration(), options);
  const int j_b = static_cast<int>(along * static_cast<double>(targets.samples.size()));
  r.revised = grounding::Retarget(targets, targets.samples[j_b].s, shift);
  r.boundary = r.source.problem.first_transport + j_b;
  std::vector<scene::Entity> entities = r.task.scene.entities();
  for (scene::Entity& e : entities) {
    if (e.id != "bin_1") continue;
    e.estimate.pose = core::SE3::Translation(Vector3d(shift.x(), shift.y(), 0)) * e.estimate.pose;
  }
  r.scene = scene::Scene(std::move(entities));
  return r;
}

// A replacement plan keeps the source plan up to the boundary bit for bit and meets the revised
// targets after it.
TEST(ReplanTest, KeepsTheSourcePlanUpToTheBoundaryBitForBit) {
  const robot::Model& model = testing::BundledRobot();
  const CanRevision rev = ReviseCanDisposal(Eigen::Vector2d(0.04, -0.03));
  const Task& task = rev.task;
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  const InvocationPlan& source = rev.source;
  ASSERT_EQ(source.summary.status, Status::kOk) << source.summary.message;
  const grounding::RetargetResult& revised = rev.revised;
  ASSERT_GT(revised.changed_samples, 0);
  const int boundary = rev.boundary;
  // As the executive replans: the real-time replan (one iteration), run to convergence when that
  // does not meet the revised targets yet. The timing from the boundary is judged in
  // ReplanTest.AMotionTheRevisedPathCannotAbsorbIsReported; here it is not.
  SolveOptions options;
  options.max_start_excursion = std::numeric_limits<double>::infinity();
  InvocationPlan replan = Replan(model, source, revised.targets, rev.scene, boundary, options);
  std::printf("replan: %s, %d iterations, %.2f ms\n", replan.summary.message.c_str(),
              replan.summary.iterations, 1e3 * replan.summary.seconds);
  if (replan.summary.status == Status::kNotConverged) {
    SolveOptions uncapped = options;
    uncapped.replan_iterations = 0;
    replan = Replan(model, source, revised.targets, rev.scene, boundary, uncapped);
    std::printf("uncapped replan: %s, %d iterations, %.2f ms\n", replan.summary.message.c_str(),
                replan.summary.iterations, 1e3 * replan.summary.seconds);
  }
  EXPECT_EQ(replan.summary.status, Status::kOk) << replan.summary.message;
  for (int k = 0; k <= boundary; ++k) {
    ASSERT_EQ(replan.z[k], source.z[k]) << "sample " << k;  // Eigen ==: every entry equal
  }
  const int pb = source.plan_index[boundary];
  ASSERT_GT(static_cast<int>(replan.plan.t.size()), pb);
  for (int i = 0; i <= pb; ++i) {
    ASSERT_EQ(replan.plan.t[i], source.plan.t[i]) << "plan sample " << i;
    ASSERT_EQ(replan.plan.z[i], source.plan.z[i]) << "plan sample " << i;
    ASSERT_EQ(replan.plan.zdot[i], source.plan.zdot[i]) << "plan sample " << i;
  }
  for (const robot::GripperCommand& c : source.plan.gripper) {
    if (c.t > source.plan.t[pb]) continue;
    bool kept = false;
    for (const robot::GripperCommand& r : replan.plan.gripper) {
      kept |= r.t == c.t && r.arm == c.arm && r.opening == c.opening;
    }
    EXPECT_TRUE(kept) << "gripper command at " << c.t;
  }
  // After the boundary the revised targets are met (the release moved by the shift).
  const grounding::TargetSample& last = revised.targets.samples.back();
  const core::SE3 X_WE =
      model.Pose(model.arms()[replan.problem.arm].tcp, replan.z[replan.problem.last_transport]);
  const Vector3d object = X_WE * targets.grasp_X_OE.Inverse().translation();
  EXPECT_LT((object - last.position).norm(), 0.005);
  const VectorXd vmax = model.max_velocity();
  for (std::size_t i = 0; i < replan.plan.zdot.size(); ++i) {
    EXPECT_TRUE((replan.plan.zdot[i].cwiseAbs().array() <= vmax.array() * (1 + 1e-9)).all());
  }
}

// A revision of the bin by -8 cm in x and +5 cm in y, judged as the executive's replans are, with
// plans that ride their acceleration limits (no reserve) and a replan free to bend from the source
// at the boundary (no continuity): the robot's motion at the boundary cannot be absorbed by the
// re-solved path within the limits (its first retimed segment carries a left arm joint past the
// next sample, unchecked for collisions), so the replan is `timing_infeasible`, names the boundary
// and the joint, and still keeps the prefix. The scenario depends on the bundled skill, the plan
// and the build options: since the retreat holds the gripper's orientation (2026-12-21) the shift
// that shows it was (-8, +5) cm a third of the way along (-5, -5 cm before). Since the finger
// pads are in the collision model (2026-12-23) no shift within ±10 cm shows it there; at target
// samples 35 and 38 of 72 (about half-way, as here) every shift of a ±8 cm grid does (carrying
// left_j2 or left_j4 0.07-0.17 rad past the next sample).
TEST(ReplanTest, AMotionTheRevisedPathCannotAbsorbIsReported) {
  const robot::Model& model = testing::BundledRobot();
  SolveOptions uncapped;
  uncapped.acceleration_reserve = 0;
  uncapped.replan_continuity_weight = 0;
  const CanRevision rev = ReviseCanDisposal(Eigen::Vector2d(-0.08, 0.05), uncapped, 0.5);
  ASSERT_EQ(rev.source.summary.status, Status::kOk) << rev.source.summary.message;
  const int boundary = rev.boundary;
  uncapped.replan_iterations = 0;
  const InvocationPlan replan =
      Replan(model, rev.source, rev.revised.targets, rev.scene, boundary, uncapped);
  std::printf("replan: %s\n", replan.summary.message.c_str());
  EXPECT_EQ(replan.summary.status, Status::kTimingInfeasible);
  EXPECT_THAT(replan.summary.message,
              ::testing::HasSubstr("sample " + std::to_string(boundary) + " (the boundary)"));
  EXPECT_THAT(replan.summary.message, ::testing::HasSubstr("left_j"));
  for (int k = 0; k <= boundary; ++k) ASSERT_EQ(replan.z[k], rev.source.z[k]) << "sample " << k;
  EXPECT_GT(replan.summary.start_excursion, uncapped.max_start_excursion);
  // Allowed any excursion, the same replan is ok: only the timing judgement differs.
  uncapped.max_start_excursion = std::numeric_limits<double>::infinity();
  EXPECT_EQ(
      Replan(model, rev.source, rev.revised.targets, rev.scene, boundary, uncapped).summary.status,
      Status::kOk);
}

// A destination moved beyond what the path can reach from the boundary (the bin 0.5 m away): the
// replan is `unreachable` and names the sample and the shortfall; its summary still says how far
// its first segment strays (measured, not the default 0: the executive adopts a short replan only
// when it is followable, clear and nearer to the revised targets than its source), and the source,
// measured against the revised targets, is farther from them than the replan.
TEST(ReplanTest, AnUnreachableRevisionIsReportedWithItsTimingAndIsNearerThanItsSource) {
  const robot::Model& model = testing::BundledRobot();
  const CanRevision rev = ReviseCanDisposal(Eigen::Vector2d(0.5, 0.0));
  ASSERT_EQ(rev.source.summary.status, Status::kOk) << rev.source.summary.message;
  SolveOptions options;
  options.replan_iterations = 0;  // to convergence, as the executive does after a real-time one
  const InvocationPlan replan =
      Replan(model, rev.source, rev.revised.targets, rev.scene, rev.boundary, options);
  std::printf("replan: %s, first segment excursion %.4f\n", replan.summary.message.c_str(),
              replan.summary.start_excursion);
  EXPECT_EQ(replan.summary.status, Status::kUnreachable);
  EXPECT_THAT(replan.summary.message, ::testing::HasSubstr("short of its target"));
  EXPECT_GT(replan.summary.max_position_error, options.position_tolerance);
  EXPECT_GT(replan.summary.start_excursion, 0.0);  // retimed from the moving boundary
  EXPECT_TRUE(std::isfinite(replan.summary.start_excursion));
  Summary source_error;
  MeasureErrors(replan.problem, rev.source.z, &source_error, rev.boundary + 1);
  std::printf("source against the revised targets: %.3f m; replan %.3f m\n",
              source_error.max_position_error, replan.summary.max_position_error);
  EXPECT_GT(source_error.max_position_error, replan.summary.max_position_error);
}

// The same revisions with the defaults — plans within 90 % of the acceleration limits, the
// replan's deviation from its source kept smooth — are followable: every one of a spread of bin
// shifts is `ok` (one real-time iteration, run to convergence if not converged, as the executive
// does), within the robot's whole limits, and its first segment stays on the path.
TEST(ReplanTest, WithTheReserveAndContinuityTheRevisionsAreFollowable) {
  const robot::Model& model = testing::BundledRobot();
  int ok = 0, total = 0;
  for (const double dx : {-0.05, 0.0, 0.05}) {
    for (const double dy : {-0.05, 0.05}) {
      const CanRevision rev = ReviseCanDisposal(Eigen::Vector2d(dx, dy));
      ASSERT_EQ(rev.source.summary.status, Status::kOk) << rev.source.summary.message;
      SolveOptions options;
      InvocationPlan replan =
          Replan(model, rev.source, rev.revised.targets, rev.scene, rev.boundary, options);
      if (replan.summary.status == Status::kNotConverged) {
        options.replan_iterations = 0;
        replan = Replan(model, rev.source, rev.revised.targets, rev.scene, rev.boundary, options);
      }
      std::printf("shift (%+.2f, %+.2f): %s\n", dx, dy, replan.summary.message.c_str());
      ++total;
      ok += replan.summary.status == Status::kOk;
      // Within the robot's limits (the base's world rates as TimePath bounds them).
      VectorXd vmax = model.max_velocity(), amax = model.max_acceleration();
      vmax[0] = vmax[1] = std::min(vmax[0], vmax[1]) / std::numbers::sqrt2;
      amax[0] = amax[1] = std::min(amax[0], amax[1]) / std::numbers::sqrt2;
      for (std::size_t i = 0; i + 1 < replan.plan.t.size(); ++i) {
        const double h = replan.plan.t[i + 1] - replan.plan.t[i];
        const VectorXd d = replan.plan.z[i + 1] - replan.plan.z[i];
        const VectorXd &v0 = replan.plan.zdot[i], &v1 = replan.plan.zdot[i + 1];
        const VectorXd a0 = (6 * d - 4 * h * v0 - 2 * h * v1) / (h * h);
        const VectorXd a1 = (-6 * d + 2 * h * v0 + 4 * h * v1) / (h * h);
        ASSERT_TRUE((a0.cwiseAbs().array() <= amax.array() * (1 + 1e-6)).all())
            << "plan segment " << i;
        ASSERT_TRUE((a1.cwiseAbs().array() <= amax.array() * (1 + 1e-6)).all())
            << "plan segment " << i;
      }
    }
  }
  EXPECT_EQ(ok, total);
}

// A replan takes at most SolveOptions::replan_iterations; replanning again from its result (the
// executive's next tick) improves it further, tick by tick until the revision is met, and an
// uncapped replan runs to convergence.
TEST(ReplanTest, RealTimeIterationsImproveTickByTick) {
  const robot::Model& model = testing::BundledRobot();
  // 4 / -3 cm: with the bundled can skill of 2026-12-19 the -5 / 4 cm revision used before cannot
  // be absorbed at the boundary (AMotionTheRevisedPathCannotAbsorbIsReported's case).
  const CanRevision rev = ReviseCanDisposal(Eigen::Vector2d(0.04, -0.03));
  ASSERT_EQ(rev.source.summary.status, Status::kOk) << rev.source.summary.message;
  const int boundary = rev.boundary;
  SolveOptions one;
  one.replan_iterations = 1;
  // Two ticks at least; one iteration may leave a 4-6 cm revision some millimetres short (the
  // executive then runs it to convergence), and the following ticks meet it (with the can skill
  // bundled on 2026-12-24 the first already does; with the one recovered from the same recording
  // by that day's perception, the fourth).
  constexpr int kTicks = 5;
  std::vector<InvocationPlan> ticks;
  ticks.push_back(Replan(model, rev.source, rev.revised.targets, rev.scene, boundary, one));
  while (ticks.size() < 2 ||
         (ticks.back().summary.status != Status::kOk && static_cast<int>(ticks.size()) < kTicks)) {
    ticks.push_back(Replan(model, ticks.back(), rev.revised.targets, rev.scene, boundary, one));
  }
  // Run to convergence the path moves farther from the source's than the ticks do; whether the
  // robot's motion at the boundary can be absorbed is judged in AMotionTheRevisedPathCannot...
  SolveOptions uncapped;
  uncapped.replan_iterations = 0;
  uncapped.max_start_excursion = std::numeric_limits<double>::infinity();
  const InvocationPlan full =
      Replan(model, rev.source, rev.revised.targets, rev.scene, boundary, uncapped);
  std::printf("replan cost by tick:");
  for (const InvocationPlan& t : ticks) std::printf(" %.6f", t.summary.total_cost);
  std::printf("; converged %.6f (%d iterations)\n", full.summary.total_cost,
              full.summary.iterations);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    EXPECT_LE(ticks[i].summary.iterations, 1) << "tick " << i;
    EXPECT_THAT(ticks[i].summary.status, ::testing::AnyOf(Status::kOk, Status::kNotConverged))
        << "tick " << i << ": " << ticks[i].summary.message;
    if (i > 0) {
      EXPECT_LT(ticks[i].summary.total_cost, ticks[i - 1].summary.total_cost) << "tick " << i;
    }
  }
  EXPECT_EQ(ticks.back().summary.status, Status::kOk)
      << kTicks << " ticks: " << ticks.back().summary.message;
  EXPECT_TRUE(full.summary.converged) << full.summary.solver_reason;
  EXPECT_GT(full.summary.iterations, 1);
  EXPECT_LE(full.summary.total_cost, ticks.front().summary.total_cost);
  EXPECT_EQ(full.summary.status, Status::kOk) << full.summary.message;
  ticks.push_back(full);
  for (const InvocationPlan& p : ticks) {
    for (int k = 0; k <= boundary; ++k) ASSERT_EQ(p.z[k], rev.source.z[k]) << "sample " << k;
  }
}

// Targets beyond the arm's reach are reported with the failing sample, not papered over.
TEST(SolveTest, UnreachableTargetsNameTheSample) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  grounding::InvocationTargets targets = task.targets.invocations.front();
  const int j = static_cast<int>(targets.samples.size()) / 2;
  for (int i = j - 2; i <= j + 2; ++i) {  // lift the middle of the transport 1.5 m
    targets.samples[i].position.z() += 1.5;
    for (grounding::ArmTarget& a : targets.samples[i].tcp) a.position.z() += 1.5;
  }
  const InvocationPlan p = Solve(model, targets, task.scene, model.HomeConfiguration());
  Print(p);
  EXPECT_EQ(p.summary.status, Status::kUnreachable);
  EXPECT_THAT(p.summary.message, ::testing::HasSubstr("sample "));
  EXPECT_THAT(p.summary.message, ::testing::HasSubstr("m short of its target"));
  const int k = p.summary.max_position_sample;
  EXPECT_GE(k, p.problem.first_transport + j - 2);
  EXPECT_LE(k, p.problem.first_transport + j + 2);
  EXPECT_GT(p.summary.max_position_error, 0.5);
}

// The local tape placement bundled before 2026-12-23 — the basket 0.5 m deep on the table, the
// table 0.3 m from the origin — is at the edge of the tape skill's reach (docs/perception.md):
// whatever the solve makes of it, its summary says so. Either the plan meets its targets clear of
// the scene, or its status names the failing sample and what is wrong there.
TEST(SolveTest, ADeepBasketIsPlannedOrReportedWithItsSample) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("tape_local", [](scene::Scene& scene) {
    const std::map<std::string, Vector3d> deep = {{"table_1", Vector3d(0.9, 0.0, 0.375)},
                                                  {"tape_1", Vector3d(0.6, 0.2, 0.775)},
                                                  {"basket_1", Vector3d(0.8, -0.15, 0.81)}};
    std::vector<scene::Entity> entities = scene.entities();
    for (scene::Entity& e : entities) {
      e.estimate.pose = core::SE3(e.estimate.pose.rotation(), deep.at(e.id));
    }
    scene = scene::Scene(std::move(entities));
  });
  const InvocationPlan p = Solve(model, task.targets.invocations.front(), task.scene,
                                 model.HomeConfiguration(core::SE2(-0.4, 0, 0)));
  Print(p);
  const SolveOptions defaults;
  if (p.summary.status == Status::kOk) {
    EXPECT_LE(p.summary.max_position_error, defaults.position_tolerance);
    EXPECT_LE(p.summary.max_angle_error, defaults.angle_tolerance);
    EXPECT_LE(p.summary.max_penetration, defaults.penetration_tolerance);
  } else {
    EXPECT_THAT(p.summary.message, ::testing::HasSubstr("sample "));
    // What it names is beyond a tolerance (the start excursion is a replan's only).
    EXPECT_TRUE(p.summary.max_position_error > defaults.position_tolerance ||
                p.summary.max_penetration > defaults.penetration_tolerance ||
                p.summary.max_angle_error > defaults.angle_tolerance)
        << p.summary.message;
  }
}

// A transport whose nominal pace asks the base for more than its speed is solved at a slower
// pace (SolveOptions::slower_time_scales), which the summary reports; a bad pace is an error.
TEST(SolveTest, TooFastAPaceIsSolvedSlower) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  SolveOptions options;
  options.build.time_scale = 0.1;  // the demonstration ten times as fast
  options.slower_time_scales.clear();
  const InvocationPlan fast = Solve(model, targets, task.scene, model.HomeConfiguration(), options);
  Print(fast);
  EXPECT_NE(fast.summary.status, Status::kOk);
  EXPECT_EQ(fast.summary.time_scale, 0.1);
  options.slower_time_scales = {3.0, 10.0};
  const InvocationPlan slower =
      Solve(model, targets, task.scene, model.HomeConfiguration(), options);
  Print(slower);
  EXPECT_EQ(slower.summary.status, Status::kOk) << slower.summary.message;
  EXPECT_GT(slower.summary.time_scale, 0.1 * (1 + 1e-12));
  EXPECT_GT(slower.summary.candidates_tried, fast.summary.candidates_tried);
  options.slower_time_scales = {2.0, -1.0};
  EXPECT_THAT([&] { Solve(model, targets, task.scene, model.HomeConfiguration(), options); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("slower_time_scales holds")));
}

// Retiming of a solved path: the plan starts at rest, stops for each gripper command and waits,
// and stays within every velocity limit (base: per world axis, so its speed is within both).
TEST(TimePathTest, StopsAtGripperCommandsAndKeepsLimits) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const InvocationPlan p =
      Solve(model, task.targets.invocations.front(), task.scene, model.HomeConfiguration());
  ASSERT_EQ(p.summary.status, Status::kOk);
  const robot::TimedPlan& plan = p.plan;
  EXPECT_EQ(plan.zdot.front(), VectorXd::Zero(model.nz()));
  for (const GripperEvent& e : p.problem.gripper) {
    if (e.sample == 0 || e.sample == p.problem.problem.K() - 1) continue;
    const int i = p.plan_index[e.sample];
    EXPECT_EQ(plan.zdot[i], VectorXd::Zero(model.nz())) << "sample " << e.sample;
    EXPECT_EQ(plan.z[i], plan.z[i - 1]);
    EXPECT_NEAR(plan.t[i] - plan.t[i - 1], SolveOptions{}.gripper_dwell, 1e-12);
  }
  const double v_planar = std::min(model.max_velocity()[0], model.max_velocity()[1]);
  for (double tau = 0; tau < plan.duration(); tau += 0.01) {
    VectorXd z(model.nz()), zd(model.nz()), zdd(model.nz());
    plan.Evaluate(tau, z, zd, zdd);
    EXPECT_LE(zd.head<2>().norm(), v_planar * (1 + 1e-9)) << "t = " << tau;
    for (int i = 2; i < model.nz(); ++i) {
      EXPECT_LE(std::abs(zd[i]), model.max_velocity()[i] * (1 + 1e-6)) << "t = " << tau;
    }
  }
  std::printf("plan: %zu samples, %.2f s, %zu gripper commands\n", plan.t.size(), plan.duration(),
              plan.gripper.size());
}

// Bimanual: the other arm holds a support point on the table through the whole transport, on
// the same time base (one configuration per sample), its gripper closing at support begin and
// opening at support end.
TEST(SolveTest, SupportingArmHoldsOnTheCommonTimeBase) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("tape_local");
  grounding::InvocationTargets targets = task.targets.invocations.front();
  const skill::ArmChoice other =
      targets.arm == skill::ArmChoice::kLeft ? skill::ArmChoice::kRight : skill::ArmChoice::kLeft;
  targets.supporting_arm = other;
  const double side = other == skill::ArmChoice::kRight ? -1.0 : 1.0;
  const Vector3d hold = targets.anchors.g + Vector3d(-0.1, 0.2 * side, -0.05);  // by the basket
  for (grounding::TargetSample& sample : targets.samples) {
    grounding::ArmTarget t;
    t.arm = other;
    t.position = hold;
    t.constrained = grounding::Constrained::kNone;
    t.gripper_closed = true;
    sample.tcp.push_back(t);
  }
  targets.schedule.push_back({skill::ContactEventKind::kSupportBegin, "support", other, 0.0});
  targets.schedule.push_back({skill::ContactEventKind::kSupportEnd, "support", other, 1.0});
  // Solved tighter than the default (1e-3: 3.1 mm / 0.044 rad here, inside the tolerances but
  // close to them) so that the check has margin.
  SolveOptions options;
  options.solver.function_tolerance = 1e-6;
  options.solver.max_iterations = 300;
  const InvocationPlan p = Solve(model, targets, task.scene, model.HomeConfiguration(), options);
  Print(p);
  ASSERT_EQ(p.summary.status, Status::kOk) << p.summary.message;
  ASSERT_GE(p.problem.supporting_arm, 0);
  const robot::ArmDescription& support = model.arms()[p.problem.supporting_arm];
  // Both arms are optimised on one time base.
  EXPECT_EQ(p.problem.problem.n(), 3 + model.arms()[p.problem.arm].dof() + support.dof());
  for (int k = p.problem.first_transport; k <= p.problem.last_transport; ++k) {
    const Vector3d at = model.Pose(support.tcp, p.z[k]).translation();
    EXPECT_LT((at - hold).norm(), 0.005) << "sample " << k;
  }
  int closes = 0, opens = 0;
  for (const robot::GripperCommand& c : p.plan.gripper) {
    if (c.arm != p.problem.supporting_arm) continue;
    closes += c.opening == 0.0;
    opens += c.opening > 0.0;
  }
  EXPECT_EQ(closes, 1);
  EXPECT_GE(opens, 1);
}

// An arm that neither manipulates nor supports folds to its stow posture over the free approach
// and holds it (it is not optimised: the plan carries exactly that path); the stow posture is
// inside the chassis footprint, above the chassis and outside the head cameras' images.
TEST(SolveTest, IdleArmStowsOverTheApproach) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  const VectorXd start = model.HomeConfiguration();
  const InvocationPlan p = Solve(model, targets, task.scene, start);
  ASSERT_EQ(p.summary.status, Status::kOk) << p.summary.message;
  ASSERT_LT(p.problem.supporting_arm, 0);
  const int idle = 1 - p.problem.arm;
  const robot::ArmDescription& arm = model.arms()[idle];
  ASSERT_GT((arm.stow - arm.home).norm(), 0.1);  // the bundled robot declares its own
  const int pregrasp = p.problem.first_transport - BuildOptions{}.pregrasp_samples;
  for (int k = 0; k < p.problem.problem.K(); ++k) {
    const VectorXd q = p.z[k].segment(arm.first_index, arm.dof());
    EXPECT_EQ(q, p.problem.problem.z_init[k].segment(arm.first_index, arm.dof())) << k;
    if (k == 0) {
      EXPECT_EQ(q, arm.home);
    }
    if (k >= pregrasp) {
      EXPECT_LT((q - arm.stow).norm(), 1e-12) << k;
    }
  }
  // Where the stowed arm is: every sphere of its arm and gripper (not the shoulder, which the
  // torso carries) over the chassis, inside its footprint, and outside both camera images.
  const RobotCollision collision = RobotCollisionModel(model);
  const int arm_group = idle == 0 ? Problem::kGroupLeftArm : Problem::kGroupRightArm;
  const int gripper_group = idle == 0 ? Problem::kGroupLeftGripper : Problem::kGroupRightGripper;
  const VectorXd stowed = p.z.back();
  const core::SE3 X_WB(core::SO3::RotZ(stowed[2]), Vector3d(stowed[0], stowed[1], 0));
  int checked = 0;
  for (const Sphere& sphere : collision.spheres) {
    if (sphere.group != arm_group && sphere.group != gripper_group) continue;
    ++checked;
    const Vector3d c_W = model.Pose(sphere.body, stowed) * sphere.center;
    const Vector3d c_B = X_WB.Inverse() * c_W;
    EXPECT_LT(c_B.x() + sphere.radius, 0.37) << sphere.name;            // chassis front
    EXPECT_LT(std::abs(c_B.y()) + sphere.radius, 0.25) << sphere.name;  // chassis sides
    EXPECT_GT(c_B.z() - sphere.radius, 0.34) << sphere.name;            // chassis top
    for (const robot::CameraDescription& camera : model.cameras()) {
      const Vector3d c_C = model.Pose(camera.frame, stowed).Inverse() * c_W;
      if (c_C.z() <= 0) continue;
      const Eigen::Vector2d px = camera.intrinsics.Project(c_C);
      const double r = camera.intrinsics.fx * sphere.radius / c_C.z();
      const bool inside = px.x() > -r && px.x() < camera.intrinsics.width + r && px.y() > -r &&
                          px.y() < camera.intrinsics.height + r;
      EXPECT_FALSE(inside) << sphere.name << " in " << camera.name << " at " << px.transpose();
    }
  }
  EXPECT_GT(checked, 5);
  // Turned off (the executive does so while that arm holds something), it stays where it was.
  SolveOptions keep;
  keep.build.stow_idle_arms = false;
  const InvocationPlan q = Solve(model, targets, task.scene, start, keep);
  for (const VectorXd& zk : q.z) {
    EXPECT_EQ(zk.segment(arm.first_index, arm.dof()), arm.home);
  }
}

// The object to grasp is an obstacle over the free approach (the fingers must not swing through
// it), and only then: from the straight final approach on the gripper closes in on it.
TEST(BuildTest, TheObjectIsAnObstacleUntilThePregrasp) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  const InvocationProblem ip =
      BuildInvocationProblem(model, targets, task.scene, model.HomeConfiguration(), 0.0);
  std::string object;  // the entity bound to the role the schedule attaches
  for (const grounding::ScheduleEvent& e : targets.schedule) {
    for (const assembly::Binding& b : targets.bindings) {
      if (e.kind == skill::ContactEventKind::kAttach && b.role == e.role) object = b.entity;
    }
  }
  ASSERT_FALSE(object.empty());
  int found = 0;
  for (const Box& box : ip.problem.obstacles) {
    if (box.name != object) continue;
    ++found;
    EXPECT_EQ(box.first_sample, 0);
    EXPECT_EQ(box.last_sample, ip.first_transport - BuildOptions{}.pregrasp_samples - 1);
    EXPECT_EQ(box.ignore_groups, 0u);
  }
  EXPECT_EQ(found, 1) << object;
}

// The table under the can keeps the gripper support_approach_margin farther off over the free
// approach, and only the gripper of the arm that grasps; every sample is covered once: the usual
// margin from the pre-grasp on (the grasp brings the fingers within 1-2 cm of it).
TEST(BuildTest, TheSupportKeepsTheGripperFartherOverTheFreeApproach) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  const BuildOptions options;
  const InvocationProblem ip =
      BuildInvocationProblem(model, targets, task.scene, model.HomeConfiguration(), 0.0, options);
  const int free_last = ip.first_transport - options.pregrasp_samples - 1;
  const unsigned own_gripper =
      1u << (model.arms()[ip.arm].name == "left" ? Problem::kGroupLeftGripper
                                                 : Problem::kGroupRightGripper);
  std::vector<int> covered(ip.problem.K(), 0);
  int widened = 0;
  for (const Box& box : ip.problem.obstacles) {
    if (box.extra_margin_groups != 0) {
      ++widened;
      EXPECT_EQ(task.scene.entity(box.name).class_name, "table") << box.name;
      EXPECT_EQ(box.extra_margin_groups, own_gripper);
      EXPECT_EQ(box.extra_margin, options.support_approach_margin);
      EXPECT_EQ(box.first_sample, 0);
      EXPECT_EQ(box.last_sample, free_last);
    }
    if (task.scene.entity(box.name).class_name != "table") continue;
    for (int k = box.first_sample; k <= std::min(box.last_sample, ip.problem.K() - 1); ++k) {
      ++covered[k];
    }
  }
  EXPECT_EQ(widened, 1);
  for (int k = 0; k < ip.problem.K(); ++k) EXPECT_EQ(covered[k], 1) << "sample " << k;
}

// A rim grasp of a symmetric object (the tape) leaves the spin about the approach axis free at
// the pre-grasp; the approach guides carry the grasp's spin back over the straight final approach
// (the fingers do not turn about the TCP beside the wall) and pull the last free samples onto
// the approach line from behind the pre-grasp.
TEST(SolveTest, TheFingersArriveTurnedAsTheyGrasp) {
  const robot::Model& model = testing::BundledRobot();
  // L1's tape, from where its can disposal ends (the local tape scene bundled before 2026-12-23,
  // its basket 0.5 m deep on the table, was at the edge of reach: the guided candidates failed and
  // the unguided fallback planned it).
  const Task l1 = Compile("l1");
  const InvocationPlan can =
      Solve(model, l1.targets.invocations.at(0), l1.scene, model.HomeConfiguration());
  ASSERT_EQ(can.summary.status, Status::kOk) << can.summary.message;
  const grounding::InvocationTargets& targets = l1.targets.invocations.at(1);
  const InvocationPlan p = Solve(model, targets, l1.scene, can.z.back());
  Print(p);
  ASSERT_EQ(p.summary.status, Status::kOk) << p.summary.message;
  EXPECT_TRUE(p.summary.guided);
  const int A = p.problem.first_transport, Pn = BuildOptions{}.pregrasp_samples;
  int guides = 0;
  for (const FrameGoal& g : p.problem.problem.goals) {
    if (g.term != Term::kApproachGuide) continue;
    ++guides;
    EXPECT_GE(g.sample, A - Pn - BuildOptions{}.guide_samples);
    EXPECT_LT(g.sample, A);
  }
  EXPECT_EQ(guides, BuildOptions{}.guide_samples + Pn);  // line guides, then spin guides
  const robot::ArmDescription& arm = model.arms()[p.problem.arm];
  const Eigen::Matrix3d R_grasp = model.Pose(arm.tcp, p.z[A]).rotation().matrix();
  for (int k = A - Pn; k < A; ++k) {
    const Eigen::Matrix3d R = model.Pose(arm.tcp, p.z[k]).rotation().matrix();
    const double turned = std::acos(std::clamp(R.col(1).dot(R_grasp.col(1)), -1.0, 1.0));
    EXPECT_LT(turned, 0.3) << "sample " << k << ": the closing axis is " << turned
                           << " rad from the grasp's";
  }
}

// Clearance is a penalty traded against the targets; L1's tape from where its can disposal ends
// releases into the basket at the edge of reach, and at the retreat's last sample, 8 cm straight
// up, the solve drove the chassis into the far table to reach it. Both guards are needed for the
// rescue (no candidate feasible as first solved: one heading, one pace) to find a plan: the
// clearance raised round by round until the chassis is out (SolveOptions::clearance_rounds), and
// the retreat's later samples allowed to fall a little short (BuildOptions::retreat_allowance).
TEST(SolveTest, ClearanceIsRaisedUntilTheRobotIsOutAndTheRetreatMayFallShort) {
  const robot::Model& model = testing::BundledRobot();
  const Task l1 = Compile("l1");
  const InvocationPlan can =
      Solve(model, l1.targets.invocations.at(0), l1.scene, model.HomeConfiguration());
  ASSERT_EQ(can.summary.status, Status::kOk) << can.summary.message;
  const grounding::InvocationTargets& targets = l1.targets.invocations.at(1);
  SolveOptions one;  // the heading toward the object only, at the demonstration's pace, guided
  one.yaw_offsets = {0.0};
  one.fallback_yaw_offsets.clear();
  one.slower_time_scales.clear();
  SolveOptions penalty_only = one;
  penalty_only.clearance_rounds = 0;
  const InvocationPlan soft = Solve(model, targets, l1.scene, can.z.back(), penalty_only);
  std::printf("clearance as a penalty only: %s\n", soft.summary.message.c_str());
  EXPECT_EQ(soft.summary.status, Status::kInCollision) << soft.summary.message;
  EXPECT_THAT(soft.summary.message, ::testing::HasSubstr("(retreat): chassis inside table_2"));
  SolveOptions exact_retreat = one;
  exact_retreat.build.retreat_allowance = 0;
  exact_retreat.build.retreat_angle_allowance = 0;
  const InvocationPlan exact = Solve(model, targets, l1.scene, can.z.back(), exact_retreat);
  std::printf("raised clearance, the retreat exact: %s\n", exact.summary.message.c_str());
  EXPECT_EQ(exact.summary.status, Status::kUnreachable) << exact.summary.message;
  EXPECT_THAT(exact.summary.message, ::testing::HasSubstr("(retreat)"));
  EXPECT_LE(exact.summary.max_penetration, one.penetration_tolerance);
  const InvocationPlan p = Solve(model, targets, l1.scene, can.z.back(), one);
  Print(p);
  ASSERT_EQ(p.summary.status, Status::kOk) << p.summary.message;
  EXPECT_TRUE(p.summary.guided);
  EXPECT_GT(p.summary.clearance_rounds, 0);  // the rescue's
  EXPECT_EQ(soft.summary.clearance_rounds, 0);
  EXPECT_LE(p.summary.max_penetration, one.penetration_tolerance);
  // The retreat's last TCP target: missed by more than the tolerance, within it plus the
  // allowance; the transport's targets within the tolerance.
  const FrameGoal* last = nullptr;
  for (const FrameGoal& g : p.problem.problem.goals) {
    if (g.term == Term::kTcp && g.sample == p.problem.problem.K() - 1) last = &g;
    if (g.sample <= p.problem.last_transport) {
      EXPECT_EQ(g.allowance, 0.0) << "sample " << g.sample;
    }
  }
  ASSERT_NE(last, nullptr);
  EXPECT_DOUBLE_EQ(last->allowance, BuildOptions{}.retreat_allowance);
  const double miss =
      (model.Pose(last->frame, p.z[last->sample]) * last->in_frame[0] - last->target[0]).norm();
  std::printf("the retreat's last TCP target missed by %.4f m\n", miss);
  EXPECT_LE(miss, one.position_tolerance + last->allowance);
  SolveOptions bad = one;
  bad.clearance_growth = 0.5;
  EXPECT_THAT([&] { Solve(model, targets, l1.scene, can.z.back(), bad); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("clearance_growth 0.5")));
}

// A goal's allowance is taken off its measured miss (and a bad one is refused by name).
TEST(MeasureErrorsTest, AGoalsAllowanceIsTakenOffItsMiss) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const InvocationPlan p =
      Solve(model, task.targets.invocations.front(), task.scene, model.HomeConfiguration());
  ASSERT_EQ(p.summary.status, Status::kOk) << p.summary.message;
  InvocationProblem ip = p.problem;
  FrameGoal* goal = nullptr;
  for (FrameGoal& g : ip.problem.goals) {
    if (g.term == Term::kObject && g.sample == ip.last_transport) goal = &g;
  }
  ASSERT_NE(goal, nullptr);
  Summary before;
  MeasureErrors(ip, p.z, &before);
  ASSERT_LT(before.max_position_error, 0.005);
  for (Vector3d& t : goal->target) t += Vector3d(0, 0, 0.05);  // 5 cm off, the orientation kept
  Summary off, allowed, covered;
  MeasureErrors(ip, p.z, &off);
  EXPECT_EQ(off.max_position_sample, ip.last_transport);
  EXPECT_NEAR(off.max_position_error, 0.05, 0.005);
  goal->allowance = 0.03;
  MeasureErrors(ip, p.z, &allowed);
  EXPECT_EQ(allowed.max_position_sample, ip.last_transport);
  EXPECT_NEAR(allowed.max_position_error, off.max_position_error - 0.03, 1e-12);
  goal->allowance = 0.1;
  MeasureErrors(ip, p.z, &covered);
  EXPECT_LE(covered.max_position_error, before.max_position_error + 1e-12);
  goal->allowance = -0.01;
  EXPECT_THAT([&] { ip.problem.Validate(); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("bad allowance")));
}

// The plan file keeps what the robot needs: read back, it is the same timed plan; a plan for
// other joints is refused with a clear message.
TEST(PlanFileTest, RoundTripsAndRefusesOtherRobots) {
  const robot::Model& model = testing::BundledRobot();
  const Task task = Compile("s4");
  const grounding::InvocationTargets& targets = task.targets.invocations.front();
  const InvocationPlan p = Solve(model, targets, task.scene, model.HomeConfiguration());
  PlanFile file;
  file.robot = model.source();
  file.joint_names.assign(model.config_names().begin() + 3, model.config_names().end());
  file.invocations.push_back(ToPlanned(model, p, targets, 0.0));
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "saki_plan_file_test.plan.json";
  SavePlanFile(path, file);
  const PlanFile back = LoadPlanFile(path);
  const robot::TimedPlan plan = ToTimedPlan(model, back, 0);
  ASSERT_EQ(plan.t.size(), p.plan.t.size());
  for (std::size_t i = 0; i < plan.t.size(); ++i) {
    EXPECT_NEAR(plan.t[i], p.plan.t[i], 1e-12);
    EXPECT_LT((plan.z[i] - p.plan.z[i]).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((plan.zdot[i] - p.plan.zdot[i]).cwiseAbs().maxCoeff(), 1e-12);
  }
  ASSERT_EQ(plan.gripper.size(), p.plan.gripper.size());
  for (std::size_t i = 0; i < plan.gripper.size(); ++i) {
    EXPECT_EQ(plan.gripper[i].arm, p.plan.gripper[i].arm);
    EXPECT_NEAR(plan.gripper[i].t, p.plan.gripper[i].t, 1e-12);
  }
  EXPECT_EQ(back.invocations[0].summary.status, "ok");
  PlanFile other = back;
  other.joint_names[0] = "elbow";
  EXPECT_THAT(
      [&] { ToTimedPlan(model, other, 0); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("joint names are not the robot's")));
  PlanFile broken = back;
  broken.invocations[0].velocities.pop_back();
  EXPECT_THAT(
      [&] { SavePlanFile(path, broken); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("one entry per time_from_start")));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace saki::wholebody
