#include "sim/mujoco_backend.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/se2.h"

namespace saki::sim {

using robot::RobotEvent;

MujocoBackend::MujocoBackend(World& world, const Options& options)
    : world_(world), options_(options), nz_(world.robot().nz()) {
  const int nv = world_.model()->nv;
  hold_ = world_.Configuration();
  z_d_.resize(nz_);
  zdot_d_.resize(nz_);
  zddot_d_.resize(nz_);
  qacc_ = Eigen::VectorXd::Zero(nv);
  tau_ = Eigen::VectorXd::Zero(nv);
  const std::size_t arms = world_.robot().arms().size();
  gripper_moving_.assign(arms, false);
  gripper_still_time_.assign(arms, 0.0);
  SAKI_THROW_UNLESS(std::isfinite(options_.gripper_speed) && options_.gripper_speed > 0,
                    "MujocoBackend: gripper_speed must be finite and > 0, got " +
                        std::to_string(options_.gripper_speed));
  for (std::size_t arm = 0; arm < arms; ++arm) {
    double opening = 0;
    for (int a : world_.finger_servo()[arm]) opening += world_.data()->ctrl[a];
    gripper_target_.push_back(opening);
    gripper_setpoint_.push_back(opening);
  }
}

double MujocoBackend::now() const { return world_.time(); }

void MujocoBackend::Send(const robot::TimedPlan& plan, double switch_time) {
  plan.Validate(nz_, static_cast<int>(world_.robot().arms().size()));
  const double tolerance = 0.5 * world_.timestep();
  const double t = now();
  SAKI_THROW_UNLESS(std::isfinite(switch_time) && switch_time >= t - tolerance,
                    "MujocoBackend::Send: plan " + std::to_string(plan.id) + ": switch time " +
                        std::to_string(switch_time) + " s is in the past (now " +
                        std::to_string(t) + " s)");
  SAKI_THROW_UNLESS(
      switch_time >= plan.start_time - tolerance && switch_time <= plan.end_time() + tolerance,
      "MujocoBackend::Send: plan " + std::to_string(plan.id) + ": switch time " +
          std::to_string(switch_time) + " s is outside the plan [" +
          std::to_string(plan.start_time) + ", " + std::to_string(plan.end_time()) + "] s");
  pending_ = Pending{plan, std::max(switch_time, t)};
}

void MujocoBackend::Activate(Pending&& pending) {
  active_ = std::move(pending.plan);
  completed_ = false;
  const double tau = pending.switch_time - active_->start_time;
  // Gripper commands before the switch belong to the part already executed.
  next_gripper_ = 0;
  while (next_gripper_ < active_->gripper.size() &&
         active_->gripper[next_gripper_].t < tau - 0.5 * world_.timestep()) {
    ++next_gripper_;
  }
  events_.push_back({RobotEvent::Kind::kPlanActivated, now(), active_->id, -1, 0.0});
}

void MujocoBackend::ApplyGripperCommands(double tau) {
  const mjModel* m = world_.model();
  while (next_gripper_ < active_->gripper.size() && active_->gripper[next_gripper_].t <= tau) {
    const robot::GripperCommand& c = active_->gripper[next_gripper_++];
    const auto& servos = world_.finger_servo()[c.arm];
    double reachable = 0;  // the command within the servos' ranges
    for (int a : servos) {
      const double each = c.opening / static_cast<double>(servos.size());
      reachable += std::clamp(each, m->actuator_ctrlrange[2 * a], m->actuator_ctrlrange[2 * a + 1]);
    }
    gripper_target_[c.arm] = reachable;
    // A new command moves the fingers from where they are (a grasp's setpoint lies beyond the
    // object it closed on: opening from there would wait until it came back to the object).
    gripper_setpoint_[c.arm] = world_.GripperOpening(c.arm);
    gripper_moving_[c.arm] = true;
    gripper_still_time_[c.arm] = 0.0;
    events_.push_back({RobotEvent::Kind::kGripperCommand, now(), active_->id, c.arm, c.opening});
  }
}

void MujocoBackend::MoveGripperSetpoints() {
  mjData* d = world_.data();
  const double step = options_.gripper_speed * world_.timestep();
  for (std::size_t arm = 0; arm < gripper_target_.size(); ++arm) {
    double& sp = gripper_setpoint_[arm];
    if (sp == gripper_target_[arm]) continue;
    sp = gripper_target_[arm] > sp ? std::min(gripper_target_[arm], sp + step)
                                   : std::max(gripper_target_[arm], sp - step);
    const auto& servos = world_.finger_servo()[arm];
    for (int a : servos) d->ctrl[a] = sp / static_cast<double>(servos.size());
  }
}

void MujocoBackend::UpdateGripperSettling() {
  const mjData* d = world_.data();
  const double dt = world_.timestep();
  for (std::size_t arm = 0; arm < gripper_moving_.size(); ++arm) {
    if (!gripper_moving_[arm]) continue;
    if (gripper_setpoint_[arm] != gripper_target_[arm]) continue;  // still on its way
    double speed = 0;
    for (int dof : world_.finger_dof()[arm]) speed = std::max(speed, std::abs(d->qvel[dof]));
    if (speed < options_.gripper_settle_speed) {
      gripper_still_time_[arm] += dt;
      if (gripper_still_time_[arm] >= options_.gripper_settle_time) {
        gripper_moving_[arm] = false;
        events_.push_back({RobotEvent::Kind::kGripperSettled, now(), active_ ? active_->id : 0,
                           static_cast<int>(arm), world_.GripperOpening(static_cast<int>(arm))});
      }
    } else {
      gripper_still_time_[arm] = 0.0;
    }
  }
}

void MujocoBackend::ControlStep() {
  const double t = now();
  if (pending_ && t >= pending_->switch_time - 0.5 * world_.timestep()) {
    Pending p = std::move(*pending_);
    pending_.reset();
    Activate(std::move(p));
  }
  world_.Step1();  // mass matrix and bias forces at the current state
  const mjModel* m = world_.model();
  mjData* d = world_.data();
  double tau_plan = 0;
  if (active_) {
    tau_plan = t - active_->start_time;
    active_->Evaluate(tau_plan, z_d_, zdot_d_, zddot_d_);
    ApplyGripperCommands(tau_plan);
    MoveGripperSetpoints();
  } else {
    MoveGripperSetpoints();
    z_d_ = hold_;
    zdot_d_.setZero();
    zddot_d_.setZero();
  }
  const double kp = options_.natural_frequency * options_.natural_frequency;
  const double kd = 2.0 * options_.damping_ratio * options_.natural_frequency;
  const auto& qadr = world_.qpos_address();
  const auto& dadr = world_.dof_address();
  qacc_.setZero();
  double base_error = 0, yaw_error = 0, joint_error_max = 0, joint_error_sq = 0;
  int worst_joint = -1;
  bool settled = true;
  for (int i = 0; i < nz_; ++i) {
    double e = z_d_[i] - d->qpos[qadr[i]];
    if (i == 2) e = core::WrapAngle(e);
    const double edot = zdot_d_[i] - d->qvel[dadr[i]];
    qacc_[dadr[i]] = zddot_d_[i] + kp * e + kd * edot;
    if (i < 2) {
      base_error += e * e;
    } else if (i == 2) {
      yaw_error = std::abs(e);
    } else {
      if (std::abs(e) > joint_error_max) {
        joint_error_max = std::abs(e);
        worst_joint = i;
      }
      joint_error_sq += e * e;
    }
    settled = settled && std::abs(e) < options_.settle_position &&
              std::abs(d->qvel[dadr[i]]) < options_.settle_velocity;
  }
  mj_mulM(m, d, tau_.data(), qacc_.data());
  // Inverse dynamics of the free motion: inertia, gravity and Coriolis, and the joints' own passive
  // forces (damping), so that the error dynamics are those of the gains alone.
  for (int i = 0; i < nz_; ++i) {
    const int v = dadr[i];
    d->ctrl[world_.motor()[i]] = tau_[v] + d->qfrc_bias[v] - d->qfrc_passive[v];
  }

  if (active_ && tau_plan >= 0.0 && tau_plan <= active_->duration()) {
    base_error = std::sqrt(base_error);
    ++stats_.samples;
    sum_base_ += base_error * base_error;
    sum_yaw_ += yaw_error * yaw_error;
    sum_joint_ += joint_error_sq;
    joint_count_ += nz_ - 3;
    stats_.max_base_position = std::max(stats_.max_base_position, base_error);
    stats_.max_base_yaw = std::max(stats_.max_base_yaw, yaw_error);
    if (joint_error_max > stats_.max_joint) {
      stats_.max_joint = joint_error_max;
      stats_.max_joint_index = worst_joint;
      stats_.max_joint_time = t;
    }
    stats_.rms_base_position = std::sqrt(sum_base_ / stats_.samples);
    stats_.rms_base_yaw = std::sqrt(sum_yaw_ / stats_.samples);
    stats_.rms_joint = std::sqrt(sum_joint_ / joint_count_);
  }
  if (active_ && !completed_ && tau_plan >= active_->duration() && settled) {
    completed_ = true;
    events_.push_back({RobotEvent::Kind::kPlanCompleted, t, active_->id, -1, 0.0});
  }
  world_.Step2();
  UpdateGripperSettling();
}

void MujocoBackend::Advance(double seconds) {
  SAKI_THROW_UNLESS(
      std::isfinite(seconds) && seconds >= 0,
      "MujocoBackend::Advance: seconds must be finite and >= 0, got " + std::to_string(seconds));
  const long steps = std::lround(seconds / world_.timestep());
  for (long k = 0; k < steps; ++k) ControlStep();
}

void MujocoBackend::Stop() {
  hold_ = world_.Configuration();
  const std::uint64_t id = active_ ? active_->id : 0;
  active_.reset();
  pending_.reset();
  events_.push_back({RobotEvent::Kind::kStopped, now(), id, -1, 0.0});
}

robot::RobotState MujocoBackend::Report() {
  robot::RobotState s;
  s.time = now();
  s.z = world_.Configuration();
  s.zdot = world_.Rate();
  for (std::size_t arm = 0; arm < world_.robot().arms().size(); ++arm) {
    s.gripper_opening.push_back(world_.GripperOpening(static_cast<int>(arm)));
  }
  if (active_) {
    s.active_plan = active_->id;
    s.plan_time = std::clamp(s.time - active_->start_time, 0.0, active_->duration());
    s.progress = active_->duration() > 0 ? s.plan_time / active_->duration() : 1.0;
  }
  s.events = std::move(events_);
  events_.clear();
  return s;
}

}  // namespace saki::sim
