#include "sim/task_world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/simulated_camera.h"

namespace saki::sim {
namespace {

std::filesystem::path Scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("saki_task_world_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

void Settle(World& world, double seconds) {
  const int steps = static_cast<int>(seconds / world.timestep());
  for (int i = 0; i < steps; ++i) world.Step();
}

// Turns the robot's base to face a world point (kinematically; the world is at rest).
void Face(World& world, const Eigen::Vector3d& p) {
  Eigen::VectorXd z = world.Configuration();
  z[2] = std::atan2(p.y() - z[1], p.x() - z[0]);
  world.SetConfiguration(z);
}

TEST(TaskWorldTest, LayoutsAreSeededAndWithinTheirRanges) {
  const TaskLayout a = MakeLayout("s4", 3), b = MakeLayout("s4", 3), c = MakeLayout("s4", 4);
  EXPECT_EQ(a.object("can").pose.translation(), b.object("can").pose.translation());
  EXPECT_EQ(a.robot_start, b.robot_start);
  EXPECT_NE(a.object("can").pose.translation(), c.object("can").pose.translation());
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const TaskLayout L = MakeLayout("s4", seed);
    const core::SE3& table = L.object("table").pose;
    const Eigen::Vector3d can = table.Inverse() * L.object("can").pose.translation();
    EXPECT_LE(std::abs(can.x()), 0.28 + 1e-9) << seed;
    EXPECT_LE(std::abs(can.y()), 0.18 + 1e-9) << seed;
    EXPECT_NEAR(can.z(), 0.375 + 0.061, 1e-9) << seed;
    const double d_table = table.translation().head<2>().norm();
    EXPECT_GE(d_table, 1.3) << seed;
    EXPECT_LE(d_table, 2.0) << seed;
    EXPECT_GE(L.object("bin").pose.translation().head<2>().norm(), 0.9) << seed;
  }
  EXPECT_THROW(MakeLayout("s99", 0), Error);
}

// Every task's layouts stay within their documented ranges over many seeds.
TEST(TaskWorldTest, EveryTasksLayoutsAreWithinTheirRanges) {
  auto on_table = [](const TaskObject& table, const TaskObject& o, double inside) {
    const Eigen::Vector3d p = table.pose.Inverse() * o.pose.translation();
    const Eigen::Vector3d half = table.geometry.size / 2;
    return std::abs(p.x()) <= half.x() - inside + 1e-9 &&
           std::abs(p.y()) <= half.y() - inside + 1e-9;
  };
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const TaskLayout t = MakeLayout("tape_local", seed);
    const TaskObject& table = t.object("table");
    const double d = table.pose.translation().head<2>().norm();
    EXPECT_GE(d, 1.4 - 1e-9) << seed;
    EXPECT_LE(d, 1.65 + 1e-9) << seed;
    EXPECT_TRUE(on_table(table, t.object("tape"), 0.12)) << seed;
    EXPECT_TRUE(on_table(table, t.object("basket"), 0.1)) << seed;
    const double apart =
        (t.object("tape").pose.translation() - t.object("basket").pose.translation())
            .head<2>()
            .norm();
    EXPECT_GE(apart, 0.25 - 1e-9) << seed;
    EXPECT_LE(apart, 0.5 + 1e-9) << seed;

    const TaskLayout s5 = MakeLayout("s5", seed);
    EXPECT_TRUE(on_table(s5.object("table"), s5.object("cup"), 0.12)) << seed;
    EXPECT_TRUE(on_table(s5.object("table"), s5.object("tray"), 0.07)) << seed;
    int balls = 0;
    for (const TaskObject& o : s5.objects) {
      if (o.class_name != "ball") continue;
      ++balls;
      EXPECT_FALSE(o.observable);
      const Eigen::Vector3d in_cup = s5.object("cup").pose.Inverse() * o.pose.translation();
      EXPECT_LT(in_cup.head<2>().norm() + o.geometry.size[0], 0.035) << "ball " << o.body;
    }
    EXPECT_EQ(balls, 3);

    const TaskLayout l = MakeLayout("l1_ab", seed);
    const TaskLayout s4 = MakeLayout("s4", seed);
    EXPECT_EQ(l.object("can").pose.translation(), s4.object("can").pose.translation());
    const Eigen::Vector2d table2 = l.object("table2").pose.translation().head<2>();
    const double to_bin = (table2 - l.object("bin").pose.translation().head<2>()).norm();
    EXPECT_GE(to_bin, 1.6 - 1e-9) << seed;
    EXPECT_LE(to_bin, 2.4 + 1e-9) << seed;
    EXPECT_LE(table2.norm(), 3.6 + 1e-9) << seed;
    EXPECT_TRUE(on_table(l.object("table2"), l.object("tape"), 0.12)) << seed;
  }
}

// The new worlds load, and what the layout placed stays put: the tape ring and the cup on their
// tables, the balls inside the cup; the checks read the start as not done.
TEST(TaskWorldTest, TapeAndPouringWorldsRestAsLaidOut) {
  for (const char* task : {"tape_local", "s5", "l1_ab"}) {
    const TaskLayout L = MakeLayout(task, 2);
    const auto dir = Scratch(std::string("rest_") + task);
    WriteTaskWorld(L, dir);
    World world = LoadTaskWorld(L, dir);
    Settle(world, 1.0);
    for (const TaskObject& o : L.objects) {
      if (!o.free) continue;
      const Eigen::Vector3d moved =
          world.BodyPose(world.BodyId(o.body)).translation() - o.pose.translation();
      EXPECT_LT(moved.norm(), 0.01) << task << " " << o.body << " moved " << moved.transpose();
    }
    const TaskCheck check = CheckTask(L, world);
    EXPECT_FALSE(check.success) << task << ": " << check.detail;
    EXPECT_FALSE(check.stages.empty()) << task;
  }
}

// The robot starts clear of everything: in its home posture, a base turn in place (the scan)
// must not sweep an arm through a table or a container. Checked as: no contact between a robot
// geom and a task object within a 5 cm margin, at every scan heading, over 30 seeds per task.
TEST(TaskWorldTest, TheRobotStartsClearOfEveryObject) {
  for (const std::string& task : TaskNames()) {
    for (std::uint64_t seed = 0; seed < 30; ++seed) {
      const TaskLayout L = MakeLayout(task, seed);
      const auto dir = Scratch("clear_" + task);
      WriteTaskWorld(L, dir);
      World world = LoadTaskWorld(L, dir);
      mjModel* m = const_cast<mjModel*>(world.model());  // test only: widen the contact margin
      for (int g = 0; g < m->ngeom; ++g) m->geom_margin[g] = 0.025;  // pairs: 5 cm
      std::vector<int> objects;
      for (const TaskObject& o : L.objects) objects.push_back(world.BodyId(o.body));
      auto is_object = [&](int body) {
        return std::find(objects.begin(), objects.end(), m->body_rootid[body]) != objects.end();
      };
      for (int h = 0; h < 8; ++h) {
        Eigen::VectorXd z = world.Configuration();
        z[2] = L.robot_start.z() + h * 0.8;
        world.SetConfiguration(z);
        const mjData* d = world.data();
        for (int c = 0; c < d->ncon; ++c) {
          const int b1 = m->geom_bodyid[d->contact[c].geom1];
          const int b2 = m->geom_bodyid[d->contact[c].geom2];
          if (b1 == 0 || b2 == 0 || is_object(b1) == is_object(b2)) continue;  // robot–object only
          ADD_FAILURE() << task << " seed " << seed << " heading " << h << ": "
                        << mj_id2name(m, mjOBJ_BODY, is_object(b1) ? b2 : b1) << " within 5 cm of "
                        << mj_id2name(m, mjOBJ_BODY, is_object(b1) ? b1 : b2);
        }
      }
    }
  }
}

TEST(TaskWorldTest, ObjectsRestAndTheCheckReadsPhysics) {
  const TaskLayout L = MakeLayout("s4", 1);
  const auto dir = Scratch("check");
  WriteTaskWorld(L, dir);
  World world = LoadTaskWorld(L, dir);
  Settle(world, 1.0);
  const Eigen::Vector3d can0 = L.object("can").pose.translation();
  const Eigen::Vector3d can1 = world.BodyPose(world.BodyId("can")).translation();
  EXPECT_LT((can1 - can0).norm(), 0.005) << "the can must rest where the layout put it";
  TaskCheck check = CheckTask(L, world);
  std::printf("before: %s\n", check.detail.c_str());
  EXPECT_FALSE(check.success);
  // Dropped into the bin, it comes to rest inside.
  const core::SE3& bin = L.object("bin").pose;
  world.SetFreeBodyPose(world.BodyId("can"),
                        core::SE3(core::SO3(), bin * Eigen::Vector3d(0.02, -0.03, 0.3)));
  Settle(world, 0.5);
  for (double waited = 0; waited < 5.0 && !Resting(L, world); waited += 0.1) Settle(world, 0.1);
  EXPECT_TRUE(Resting(L, world)) << "the can must come to rest in the bin";
  check = CheckTask(L, world);
  std::printf("after: %s\n", check.detail.c_str());
  EXPECT_TRUE(check.success) << check.detail;
}

TEST(SimulatedCameraTest, SeesWhatIsInViewAndNotOccluded) {
  const TaskLayout L = MakeLayout("s4", 2);
  const auto dir = Scratch("camera");
  WriteTaskWorld(L, dir);
  World world = LoadTaskWorld(L, dir);
  SimulatedCamera camera(world, L, 7);
  const TaskObject& bin = L.object("bin");
  // Facing away: nothing.
  Face(world, -bin.pose.translation());
  EXPECT_FALSE(camera.Visible(bin));
  // Facing the bin: seen, with noise and a depth bias that grows with distance.
  Face(world, bin.pose.translation());
  double fraction = 0;
  ASSERT_TRUE(camera.Visible(bin, &fraction));
  std::printf("bin visible, %.2f of its rays\n", fraction);
  SimulatedCamera::Options quiet;
  quiet.outlier_probability = 0;
  quiet.confusion_probability = 0;
  SimulatedCamera sampler(world, L, 11, quiet);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double distance = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    world.Step();
    for (const scene::Observation& o : sampler.Poll()) {
      if (o.class_name != "bin") continue;
      mean += o.pose.translation() - bin.pose.translation();
      distance = o.distance;
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  mean /= n;
  std::printf("bin at %.2f m: mean error %.3f m over %d frames (bias model %.3f m)\n", distance,
              mean.norm(), n, quiet.depth_bias * distance * distance);
  EXPECT_NEAR(mean.norm(), quiet.depth_bias * distance * distance, 0.01);
  // A can on the floor just behind the bin's far wall is hidden by it.
  const int cam_id = world.CameraId("head_left");
  const Eigen::Vector3d cam(world.data()->cam_xpos[3 * cam_id],
                            world.data()->cam_xpos[3 * cam_id + 1], 0.0);
  Eigen::Vector3d away = bin.pose.translation() - cam;
  away.z() = 0;
  away.normalize();
  const Eigen::Vector3d hidden = bin.pose.translation() + 0.27 * away;
  world.SetFreeBodyPose(world.BodyId("can"),
                        core::SE3(core::SO3(), Eigen::Vector3d(hidden.x(), hidden.y(), 0.062)));
  mj_forward(world.model(), world.data());
  EXPECT_FALSE(camera.Visible(L.object("can"), &fraction)) << fraction << " of its rays hit it";
}

}  // namespace
}  // namespace saki::sim
