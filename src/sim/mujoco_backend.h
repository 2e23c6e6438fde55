#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "robot/backend.h"
#include "sim/world.h"

namespace saki::sim {

/// How closely the simulated robot followed its plans.
struct TrackingStats {
  long samples = 0;              ///< control steps with a plan in progress
  double rms_base_position = 0;  ///< [m]
  double max_base_position = 0;  ///< [m]
  double rms_base_yaw = 0;       ///< [rad]
  double max_base_yaw = 0;       ///< [rad]
  double rms_joint = 0;          ///< [rad] over all arm joints and steps
  double max_joint = 0;          ///< [rad]
  int max_joint_index = -1;      ///< the entry of z where max_joint occurred
  double max_joint_time = 0;     ///< [s] and when
};

/// The simulated robot: a RobotBackend that steps a World's physics.
///
/// Every physics step (the world's timestep, 2 ms in the bundled robot) a computed-torque
/// controller tracks the active plan: τ = M(q)(q̈_d + Kp e + Kd ė) + bias(q, q̇) on the base and arm
/// joints through their motors (clamped to the motors' torque limits), with the gravity and
/// Coriolis terms of the current state; the fingers are position servos with a force limit, so a
/// grasp holds only by friction, and their setpoint moves toward a commanded opening at
/// Options::gripper_speed. With no plan the robot holds its configuration.
class MujocoBackend final : public robot::RobotBackend {
 public:
  struct Options {
    double natural_frequency = 30.0;  ///< [rad/s] of the tracking error dynamics
    double damping_ratio = 1.0;
    double settle_position = 0.005;  ///< [m, rad] error below which a completed plan has settled
    double settle_velocity = 0.02;   ///< [m/s, rad/s]
    double gripper_settle_speed = 0.002;  ///< [m/s] finger speed below which a gripper has settled
    double gripper_settle_time = 0.05;    ///< [s] it must stay below that speed this long
    /// [m/s] how fast a commanded opening is reached: the finger servos' setpoint moves toward
    /// the command at this rate (a real gripper's speed setting), so that the pads meet an object
    /// at a few centimetres per second instead of slamming into it (and through a thin wall).
    double gripper_speed = 0.1;
  };

  explicit MujocoBackend(World& world) : MujocoBackend(world, Options{}) {}
  MujocoBackend(World& world, const Options& options);

  void Send(const robot::TimedPlan& plan, double switch_time) override;
  robot::RobotState Report() override;
  void Advance(double seconds) override;
  void Stop() override;
  double now() const override;

  /// Tracking errors accumulated while plans were in progress (simulation diagnostics).
  const TrackingStats& tracking() const { return stats_; }
  void ResetTracking() {
    stats_ = {};
    sum_base_ = sum_yaw_ = sum_joint_ = 0;
    joint_count_ = 0;
  }

 private:
  struct Pending {
    robot::TimedPlan plan;
    double switch_time;
  };
  void ControlStep();
  void Activate(Pending&& pending);
  void ApplyGripperCommands(double tau);
  void MoveGripperSetpoints();
  void UpdateGripperSettling();

  World& world_;
  Options options_;
  int nz_;
  std::optional<robot::TimedPlan> active_;
  std::optional<Pending> pending_;
  std::size_t next_gripper_ = 0;
  bool completed_ = false;
  Eigen::VectorXd hold_;  // setpoint without a plan
  std::vector<robot::RobotEvent> events_;
  // Gripper settling: per arm, whether a command is in flight and how long it has been still.
  std::vector<bool> gripper_moving_;
  std::vector<double> gripper_still_time_;
  // The commanded opening and the servos' current setpoint (which moves toward it), per arm.
  std::vector<double> gripper_target_, gripper_setpoint_;
  // Preallocated control workspace.
  Eigen::VectorXd z_d_, zdot_d_, zddot_d_, qacc_, tau_;
  TrackingStats stats_;
  double sum_base_ = 0, sum_yaw_ = 0, sum_joint_ = 0;
  long joint_count_ = 0;
};

}  // namespace saki::sim
