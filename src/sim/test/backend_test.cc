#include "sim/mujoco_backend.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/scripted_motion.h"

namespace saki::sim {
namespace {

using robot::RobotEvent;
using ::testing::HasSubstr;

int Count(const std::vector<RobotEvent>& events, RobotEvent::Kind kind, std::uint64_t plan = 0) {
  int n = 0;
  for (const auto& e : events) n += e.kind == kind && (plan == 0 || e.plan_id == plan);
  return n;
}

const RobotEvent* Find(const std::vector<RobotEvent>& events, RobotEvent::Kind kind) {
  for (const auto& e : events) {
    if (e.kind == kind) return &e;
  }
  return nullptr;
}

class BackendTest : public ::testing::Test {
 protected:
  BackendTest() : world_(World::Load("empty")), backend_(world_) {}
  // A 3 s motion of every joint, starting at the current state.
  robot::TimedPlan Motion(std::uint64_t id, double start) {
    robot::TimedPlan plan =
        ScriptedWholeBodyMotion(world_.robot(), world_.Configuration(), 3.0, start, 0.4);
    plan.id = id;
    return plan;
  }
  World world_;
  MujocoBackend backend_;
};

TEST_F(BackendTest, HoldsStillWithoutAPlan) {
  const Eigen::VectorXd z0 = world_.Configuration();
  backend_.Advance(1.0);
  const robot::RobotState s = backend_.Report();
  EXPECT_NEAR(s.time, 1.0, 1e-9);
  EXPECT_LT((s.z - z0).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_FALSE(s.active_plan.has_value());
  EXPECT_TRUE(s.events.empty());
}

TEST_F(BackendTest, ReportsActivationProgressAndCompletion) {
  const robot::TimedPlan plan = Motion(7, backend_.now());
  backend_.Send(plan, backend_.now());
  backend_.Advance(1.5);
  robot::RobotState s = backend_.Report();
  ASSERT_TRUE(s.active_plan.has_value());
  EXPECT_EQ(*s.active_plan, 7u);
  EXPECT_NEAR(s.progress, 0.5, 0.01);
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kPlanActivated, 7), 1);
  EXPECT_NEAR(Find(s.events, RobotEvent::Kind::kPlanActivated)->time, 0.0, 1e-9);
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kPlanCompleted), 0);
  backend_.Advance(2.0);
  s = backend_.Report();
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kPlanActivated), 0);  // reported once only
  ASSERT_EQ(Count(s.events, RobotEvent::Kind::kPlanCompleted, 7), 1);
  EXPECT_GE(Find(s.events, RobotEvent::Kind::kPlanCompleted)->time, plan.end_time() - 1e-9);
  EXPECT_DOUBLE_EQ(s.progress, 1.0);
  EXPECT_LT((s.z - plan.z.back()).cwiseAbs().maxCoeff(), 0.005);
}

TEST_F(BackendTest, ReplacementTakesOverAtItsSwitchTimeOnly) {
  const robot::TimedPlan a = Motion(1, 0.0);
  backend_.Send(a, 0.0);
  backend_.Advance(1.0);
  // B equals A up to 1.5 s, then moves the base 0.2 m further in x by the end.
  robot::TimedPlan b = a;
  b.id = 2;
  for (std::size_t k = 0; k < b.t.size(); ++k) {
    if (b.t[k] <= 1.5) continue;
    const double u = (b.t[k] - 1.5) / (b.duration() - 1.5);
    b.z[k][0] += 0.2 * u * u * (3 - 2 * u);
    b.zdot[k][0] += 0.2 * 6 * u * (1 - u) / (b.duration() - 1.5);
  }
  backend_.Send(b, 1.5);
  backend_.Advance(0.4);  // t = 1.4: still A
  robot::RobotState s = backend_.Report();
  EXPECT_EQ(*s.active_plan, 1u);
  backend_.Advance(0.2);  // t = 1.6: B took over at 1.5
  s = backend_.Report();
  EXPECT_EQ(*s.active_plan, 2u);
  const RobotEvent* activated = Find(s.events, RobotEvent::Kind::kPlanActivated);
  ASSERT_NE(activated, nullptr);
  EXPECT_EQ(activated->plan_id, 2u);
  EXPECT_NEAR(activated->time, 1.5, world_.timestep());
  backend_.Advance(2.0);
  s = backend_.Report();
  EXPECT_NEAR(s.z[0], b.z.back()[0], 0.005);
  EXPECT_GT(std::abs(s.z[0] - a.z.back()[0]), 0.19);
}

TEST_F(BackendTest, RejectsBadPlansAndKeepsMoving) {
  const robot::TimedPlan a = Motion(1, 0.0);
  backend_.Send(a, 0.0);
  backend_.Advance(1.0);
  robot::TimedPlan bad = a;
  bad.id = 3;
  bad.z[10][4] = std::nan("");
  EXPECT_THAT([&] { backend_.Send(bad, 1.2); },
              ::testing::ThrowsMessage<Error>(HasSubstr("sample 10: z or zdot is not finite")));
  EXPECT_THAT([&] { backend_.Send(a, 0.5); },
              ::testing::ThrowsMessage<Error>(HasSubstr("in the past")));
  EXPECT_THAT([&] { backend_.Send(a, 10.0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("outside the plan")));
  robot::TimedPlan unordered = a;
  unordered.t[5] = unordered.t[4];
  EXPECT_THROW(backend_.Send(unordered, 1.2), Error);
  robot::TimedPlan wrong_size = a;
  wrong_size.z[0].resize(5);
  EXPECT_THROW(backend_.Send(wrong_size, 1.2), Error);
  robot::TimedPlan bad_gripper = a;
  bad_gripper.gripper = {{0.5, 4, 0.0}};
  EXPECT_THROW(backend_.Send(bad_gripper, 1.2), Error);
  backend_.Advance(2.5);
  const robot::RobotState s = backend_.Report();
  EXPECT_EQ(*s.active_plan, 1u);
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kPlanCompleted, 1), 1);
}

TEST_F(BackendTest, GripperCommandsAndSettling) {
  robot::TimedPlan plan =
      RestToRestPlan({world_.Configuration(), world_.Configuration()}, {1.0}, backend_.now());
  plan.id = 5;
  plan.gripper = {{0.2, 0, 0.0}, {0.2, 1, 0.04}};
  backend_.Send(plan, backend_.now());
  backend_.Advance(1.5);
  const robot::RobotState s = backend_.Report();
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kGripperCommand), 2);
  EXPECT_EQ(Count(s.events, RobotEvent::Kind::kGripperSettled), 2);
  ASSERT_EQ(s.gripper_opening.size(), 2u);
  EXPECT_LT(s.gripper_opening[0], 0.002);  // closed on nothing: the pads meet
  EXPECT_NEAR(s.gripper_opening[1], 0.04, 0.002);
  for (const auto& e : s.events) {
    if (e.kind == RobotEvent::Kind::kGripperCommand) {
      EXPECT_NEAR(e.time, 0.2, 0.003);
    } else if (e.kind == RobotEvent::Kind::kGripperSettled) {
      EXPECT_GT(e.time, 0.2);
    }
  }
}

// The fingers travel at the gripper's speed (0.1 m/s of opening by default), from where they are.
TEST_F(BackendTest, GrippersMoveAtTheirSpeed) {
  robot::TimedPlan plan =
      RestToRestPlan({world_.Configuration(), world_.Configuration()}, {2.0}, backend_.now());
  plan.id = 6;
  const double t0 = backend_.now();
  plan.gripper = {{0.1, 0, 0.0}, {1.5, 0, 0.1}};
  const double open = world_.GripperOpening(0);
  ASSERT_NEAR(open, 0.1, 1e-6);
  backend_.Send(plan, t0);
  backend_.Advance(0.1 + 0.3);  // 0.3 s of closing: 3 cm at 0.1 m/s
  EXPECT_NEAR(world_.GripperOpening(0), open - 0.03, 0.004);
  backend_.Advance(1.3);  // closed by now (1 s for 10 cm) and reopening for 0.2 s
  EXPECT_NEAR(world_.GripperOpening(0), 0.02, 0.004);
  backend_.Advance(1.0);
  EXPECT_NEAR(world_.GripperOpening(0), 0.1, 0.002);
  MujocoBackend::Options bad;
  bad.gripper_speed = 0;
  EXPECT_THAT([&] { MujocoBackend b(world_, bad); },
              ::testing::ThrowsMessage<Error>(HasSubstr("gripper_speed must be finite and > 0")));
}

TEST_F(BackendTest, StopHoldsAndDropsPlans) {
  backend_.Send(Motion(1, 0.0), 0.0);
  backend_.Advance(1.0);
  backend_.Stop();
  const robot::RobotState stopped = backend_.Report();
  EXPECT_EQ(Count(stopped.events, RobotEvent::Kind::kStopped), 1);
  EXPECT_FALSE(stopped.active_plan.has_value());
  backend_.Advance(1.0);
  const robot::RobotState later = backend_.Report();
  // It brakes from its speed at the stop, then stays: near where it was stopped.
  EXPECT_LT((later.z - stopped.z).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_LT(later.zdot.cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(BackendTest, TrackingIsTightAtScriptedSpeeds) {
  // What `saki sim` reports: max error under 1 cm and 0.01 rad.
  robot::TimedPlan plan = ScriptedWholeBodyMotion(world_.robot(), world_.Configuration(), 8.0, 0.0);
  backend_.Send(plan, 0.0);
  backend_.Advance(8.5);
  const TrackingStats& stats = backend_.tracking();
  EXPECT_GT(stats.samples, 3900);
  EXPECT_LT(stats.max_base_position, 0.01);
  EXPECT_LT(stats.max_base_yaw, 0.01);
  EXPECT_LT(stats.max_joint, 0.01);
}

}  // namespace
}  // namespace saki::sim
