#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/se3.h"
#include "robot/model.h"

struct mjModel_;
struct mjData_;

namespace saki::sim {

/// A MuJoCo world holding the robot: the compiled model, its state, and the robot::Model derived
/// from the same MJCF. Ground truth lives here and nowhere else; planning code never sees a World.
class World {
 public:
  /// Loads a world MJCF. `file_or_name` is a path, or the name of a bundled world
  /// (assets/worlds/<name>.xml). Throws saki::Error naming the file on any problem.
  static World Load(std::string_view file_or_name);
  /// The path a world name or file argument refers to (bundled names resolved).
  static std::filesystem::path Resolve(std::string_view file_or_name);
  /// Names of the bundled worlds.
  static std::vector<std::string> BundledNames();

  World(World&&) noexcept;
  World& operator=(World&&) = delete;
  ~World();

  const mjModel_* model() const { return m_; }
  mjData_* data() { return d_; }
  const mjData_* data() const { return d_; }
  const robot::Model& robot() const { return robot_; }
  const std::filesystem::path& file() const { return file_; }

  /// Sets the robot's configuration z (and zero rates), keeping everything else, then recomputes
  /// the derived quantities (mj_forward). Also sets the controllers' setpoints implied by it.
  void SetConfiguration(const Eigen::VectorXd& z);
  /// Measured configuration and rate of the robot.
  Eigen::VectorXd Configuration() const;
  Eigen::VectorXd Rate() const;

  /// [m] distance between the finger pads of arm `arm` (sum of the finger joint positions).
  double GripperOpening(int arm) const;
  /// Opens or closes arm `arm`'s gripper to `opening` [m] at once (finger positions and their
  /// servo setpoints), for setting up a scene.
  void SetGripper(int arm, double opening);

  /// MuJoCo ids by name; throw saki::Error naming the world when absent.
  int BodyId(std::string_view name) const;
  int CameraId(std::string_view name) const;
  /// World pose of a body (ground truth).
  core::SE3 BodyPose(int body) const;
  /// Whether `body` touches both fingers of one gripper (held in a pinch), from the current
  /// contacts.
  bool Pinched(int body) const;
  /// A current contact between two bodies (MuJoCo's, after the last step or forward pass).
  struct Contact {
    std::string body1, body2;
    double distance = 0;  ///< [m] signed: negative is penetration
  };
  /// The current contacts, except those with the world body itself (the floor).
  std::vector<Contact> Contacts() const;
  /// Places a body that has a free joint (ground truth setup; zero velocity).
  void SetFreeBodyPose(int body, const core::SE3& X_WB);

  /// One physics step. Throws saki::Error if MuJoCo reports a full contact or constraint buffer
  /// or an unstable simulation, naming the limit to raise.
  void Step();
  /// Splits Step() around the control computation: Step1() computes everything that depends on
  /// positions and velocities (mass matrix, bias forces), Step2() applies controls and integrates.
  void Step1();
  void Step2();
  double time() const;
  double timestep() const;

  /// Per entry of z: MuJoCo qpos address, dof address and the motor driving it.
  const std::vector<int>& qpos_address() const { return qpos_adr_; }
  const std::vector<int>& dof_address() const { return dof_adr_; }
  const std::vector<int>& motor() const { return motor_; }
  /// Per arm: finger qpos addresses and the finger servos.
  const std::vector<std::vector<int>>& finger_qpos() const { return finger_qpos_; }
  const std::vector<std::vector<int>>& finger_dof() const { return finger_dof_; }
  const std::vector<std::vector<int>>& finger_servo() const { return finger_servo_; }

 private:
  World(mjModel_* m, std::filesystem::path file);
  void CheckWarnings();

  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  std::filesystem::path file_;
  robot::Model robot_;
  std::vector<int> qpos_adr_, dof_adr_, motor_;
  std::vector<std::vector<int>> finger_qpos_, finger_dof_, finger_servo_;
  std::vector<int> warning_counts_;
};

}  // namespace saki::sim
