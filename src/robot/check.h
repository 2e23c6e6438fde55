#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace saki::robot {

/// Largest disagreements found by CheckKinematics.
struct KinematicsCheck {
  int samples = 0;                ///< random configurations tried
  int frames = 0;                 ///< kinematic frames compared per configuration
  double pose_vs_mujoco = 0;      ///< max |position| [m] or |rotation-matrix entry| difference
  double jacobian_vs_mujoco = 0;  ///< max |entry| difference against mj_jac
  double jacobian_vs_finite_differences = 0;  ///< max |entry| against central differences
  std::string pose_frame, jacobian_frame, finite_difference_frame;  ///< where each max occurred
  /// The collision geometries (Model::collision_geoms), sliding ones at a random travel within
  /// their range: how many, and the largest pose difference against MuJoCo's geom pose.
  int collision_geoms = 0;
  double collision_vs_mujoco = 0;
  std::string collision_geom;
  double worst() const;
};

/// Compares robot::Model against MuJoCo's own kinematics (mj_kinematics, mj_camlight, mj_jac) for
/// every body, site, geom and fixed camera that depends only on the whole-body configuration, at
/// `samples` seeded random configurations within the joint limits (base anywhere in ±5 m), and
/// the Jacobians against central finite differences of the model's own forward kinematics; and
/// the collision geometries' poses (a sliding finger's at a random travel) against MuJoCo's.
/// Throws saki::Error if the MJCF cannot be loaded or described.
KinematicsCheck CheckKinematics(const std::filesystem::path& mjcf, int samples, std::uint64_t seed);

}  // namespace saki::robot
