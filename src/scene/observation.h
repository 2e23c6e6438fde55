#pragma once

#include <string>
#include <vector>

#include "core/se3.h"
#include "scene/scene.h"

namespace saki::scene {

/// One detection of an object by a camera: what the detector saw, never which entity it was —
/// identity is the estimator's job (execution::SceneEstimator).
struct Observation {
  double time = 0;         ///< [s] robot clock of the image
  std::string source;      ///< the camera, e.g. "head_left"
  std::string class_name;  ///< the detector's class, e.g. "can" (it may be wrong)
  /// The object model of that class as the detector fits it (shape, size, opening).
  Geometry geometry;
  core::SE3 pose;  ///< X_WE: the geometry's centre in the world frame
  /// Covariance of the pose error [x, y, z (m), rx, ry, rz (rad)], world-aligned, as the sensor
  /// model states it. Rotation components the object's symmetry leaves unobservable carry a
  /// variance of 1e4 or more.
  Matrix6d covariance = Matrix6d::Identity();
  double distance = 0;  ///< [m] camera to the object's centre
};

/// Where observations come from: a simulated camera (sim::SimulatedCamera) or a real perception
/// pipeline. Declared here, above both the executive and the simulator.
class ObservationSource {
 public:
  virtual ~ObservationSource() = default;
  /// Everything detected since the previous call, oldest first.
  virtual std::vector<Observation> Poll() = 0;
};

/// Rotation variance at or above which an observation's rotation component is unobservable.
inline constexpr double kUnobservedVariance = 1e4;

}  // namespace saki::scene
