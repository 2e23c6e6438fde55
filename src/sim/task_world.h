#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/se3.h"
#include "scene/scene.h"
#include "sim/world.h"

/// Task worlds: seeded layouts of a task's objects around the robot, written as MuJoCo worlds,
/// and the physics success checks that judge a trial. Ground truth: nothing here reaches the
/// planner; the executive sees the world only through the simulated camera and the robot backend.
namespace saki::sim {

/// One object of a task world. `body` is the MuJoCo body name: the simulator's identity of the
/// object, which never leaves `sim` (observations carry a class, never this name).
struct TaskObject {
  std::string body;        ///< e.g. "can", "bin"
  std::string class_name;  ///< what a detector reports: "can", "bin", "table"
  scene::Geometry geometry;
  core::SE3 pose;     ///< X_WO at the start: the geometry's centre, z up
  bool free = false;  ///< a free body (moved by physics), else welded to the world
  double mass = 0;    ///< [kg], free bodies
  Eigen::Vector3d rgb = Eigen::Vector3d(0.6, 0.6, 0.6);
  /// [m] > 0: the cylinder is a ring (a roll of tape) with this inner radius, built from wall
  /// segments, so that a gripper can pinch its wall.
  double ring_inner_radius = 0;
  bool bottom = false;     ///< a ring with a bottom: an open-topped cup
  bool observable = true;  ///< false: the camera does not report it (the balls in a cup)
  bool mocap = false;      ///< moved kinematically (recordings), not by physics
  bool speckled = false;   ///< a speckled cube texture (for stereo matching in recordings)
  /// Free bodies: MuJoCo's sliding, torsional and rolling friction (rolling in metres); welded
  /// bodies use 0.8 0.01 0.001.
  Eigen::Vector3d friction = Eigen::Vector3d(1.0, 0.02, 0.002);
  /// MuJoCo's geom priority: a contact takes the friction of its higher-priority geom (equal
  /// priorities take the larger friction of the two).
  int contact_priority = 0;
};

/// A seeded task layout: where everything starts.
struct TaskLayout {
  std::string task;  ///< "s4"
  std::uint64_t seed = 0;
  std::vector<TaskObject> objects;
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();  ///< base x, y [m], yaw [rad]
  const TaskObject& object(std::string_view body) const;  ///< throws if absent
};

/// Names of the tasks MakeLayout knows.
std::vector<std::string> TaskNames();

/// The layout of `task` for `seed` (same seed, same layout). Ranges (docs/execution.md):
///  - s4: a 0.8 × 0.6 × 0.75 m table whose centre is 1.3–2.0 m from the robot at a bearing
///    within ±0.7 rad of +x and a yaw within ±0.4 rad; a 330 ml can (r 0.033 m, h 0.122 m) on the
///    table top, 0.12 m or more inside its edges, on the half facing the robot's start; a
///    0.3 × 0.3 × 0.4 m open floor bin 1.2–2.2 m from the table centre, at a bearing that keeps
///    it 0.4 m or more clear of the table and 0.9 m or more from the robot; the robot at the
///    origin facing a random heading in [−π, π) (it may have to turn to see the objects);
///  - tape_local: a 1.2 × 0.7 × 0.75 m table whose centre is 1.4–1.65 m ahead of the robot
///    (bearing within ±0.3 rad, yaw within ±0.3 rad); a roll of tape (outer radius 0.05 m, inner
///    0.035 m, 0.05 m high) and an open 0.3 × 0.22 × 0.12 m basket on the table, both in the
///    half facing the robot within 0.3 m of that edge and 0.12 m or more inside the others,
///    0.25–0.5 m apart; the robot at the origin facing the table within ±0.5 rad;
///  - s5: a 1.2 × 0.7 × 0.75 m table 1.3–1.9 m from the robot (bearing ±0.6 rad, yaw ±0.4 rad);
///    an open cup (outer radius 0.04 m, 0.1 m high, 5 mm walls and bottom) holding three balls
///    (radius 12 mm, side by side on the bottom) and an open 0.3 × 0.2 × 0.04 m tray, both on
///    the table half facing the robot, 0.25–0.45 m apart, ≥ 0.12 m inside the edges; the robot
///    at the origin facing a random heading;
///  - l1_ab: the s4 layout of the same seed plus a 1.0 × 0.6 × 0.75 m second table 1.6–2.4 m
///    from the bin (0.9 m clear of it and of the first table, within 3.6 m of the start) with the
///    tape and basket placed as in tape_local on its edge facing the bin.
/// Throws saki::Error for an unknown task.
TaskLayout MakeLayout(std::string_view task, std::uint64_t seed);

/// Writes the layout as a MuJoCo world into `dir`: `world.xml` (textured objects, lights, the
/// floor) and a copy of the robot MJCF it includes, so that the folder loads on its own (e.g. in
/// MuJoCo's viewer). Returns the world file.
std::filesystem::path WriteTaskWorld(const TaskLayout& layout, const std::filesystem::path& dir);

/// Loads the world written by WriteTaskWorld and places the robot at its start in the home
/// posture with open grippers.
World LoadTaskWorld(const TaskLayout& layout, const std::filesystem::path& dir);

/// The verdict of a task's success check, read from physics state only.
struct TaskCheck {
  bool success = false;
  std::string detail;  ///< what was measured, e.g. "can at (0.02, −0.05, 0.07) in the bin frame"
  /// Per stage of a multi-stage task (l1_ab: can_in_bin, tape_in_basket), whether it holds.
  std::vector<std::pair<std::string, bool>> stages;
};

/// The task's success check on the world's current state: s4 — the can's centre inside the bin's
/// inner volume; tape_local — the tape's centre inside the basket's inner volume; s5 — every ball
/// inside the tray, the cup upright (tilt below 0.3 rad) and set down (on the table, touching
/// no finger); l1_ab — both of its stages. (Trials wait for Resting() first.)
TaskCheck CheckTask(const TaskLayout& layout, const World& world);

/// Whether every free object of the layout moves slower than 0.05 m/s (linear, at its centre
/// of mass) and 0.5 rad/s.
bool Resting(const TaskLayout& layout, const World& world);

}  // namespace saki::sim
