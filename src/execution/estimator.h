#pragma once

#include <map>
#include <string>
#include <vector>

#include "scene/observation.h"
#include "scene/scene.h"

namespace saki::execution {

/// What the estimator did with one observation.
enum class Verdict {
  kAccepted,   ///< updated an estimate (its revision increased)
  kOutlier,    ///< beyond the gate of the nearest estimate of its class, within outlier_radius
  kAmbiguous,  ///< within the gate of two estimates of its class: kept both as they were
  kTentative,  ///< matched no estimate: counts toward a new entity
  kConfirmed,  ///< made a new entity (the tentative track reached `confirm` hits)
  kIgnored,    ///< of an attached entity's class at its place (the gripper holds it)
};

const char* VerdictName(Verdict v);

struct Decision {
  Verdict verdict = Verdict::kTentative;
  std::string entity;   ///< the entity concerned (none for tentative)
  double distance = 0;  ///< [m] observation to the estimate it was compared with
};

struct EstimatorOptions {
  /// [m] an observation of an entity's class within max(gate, 4σ) of its estimate (σ from the
  /// estimate's and the observation's position covariances) is consistent with it.
  double gate = 0.15;
  /// [m] farther than the gate but within this of the nearest estimate: an outlier (rejected and
  /// recorded), not a new object.
  double outlier_radius = 1.0;
  /// Two estimates within the gate whose distances differ by less than this factor: ambiguous.
  double ambiguity_ratio = 1.5;
  int confirm = 3;              ///< consistent sightings before an unseen object becomes an entity
  double tentative_gate = 0.1;  ///< [m] for grouping those sightings
  double tentative_expiry = 2;  ///< [s] a tentative track without a sighting this long is dropped
  /// [m/√s] process noise of a resting object's position (its estimate's variance grows by
  /// drift² per second), so later, closer views weigh in instead of being averaged away.
  double drift = 0.02;
};

/// Scene estimates from observations (paper §Stateful closed-loop execution: persistent scene
/// estimates with acceptance gating).
///
/// Association is by class and distance: an observation updates the nearest estimate of its
/// class when it is consistent with it and not ambiguous (a Kalman update of position and, where
/// observed, yaw); an outlier is rejected and recorded on the entity it contradicts; what matches
/// nothing starts a tentative track that becomes entity "<class>_<n>" after `confirm` sightings.
/// An entity that is not observed (occluded, out of view) keeps its estimate. Attached entities
/// are not updated from observations: they follow the robot's kinematics (SetAttachedPose).
class SceneEstimator {
 public:
  explicit SceneEstimator(const EstimatorOptions& options = {});

  /// Ingests one observation and says what it did.
  Decision Ingest(const scene::Observation& observation);

  /// Marks an entity as held by the robot (observations of it are ignored) or released.
  void Attach(const std::string& id);
  void Detach(const std::string& id);
  bool attached(const std::string& id) const;
  /// The pose of a held entity, from the robot's kinematics (a revision like any update).
  void SetAttachedPose(const std::string& id, const core::SE3& pose, double time);

  const scene::Scene& scene() const { return scene_; }

 private:
  struct Tentative {
    std::string class_name;
    scene::Geometry geometry;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    double last_time = 0;
    double yaw = 0;
    scene::Matrix6d covariance = scene::Matrix6d::Identity();
    int count = 0;
  };
  void Update(const scene::Entity& e, const scene::Observation& o, double distance);
  Decision Track(const scene::Observation& o);

  EstimatorOptions options_;
  scene::Scene scene_;
  std::vector<Tentative> tentative_;
  std::map<std::string, bool> attached_;
  std::map<std::string, double> last_update_;  // per entity: time of its last update
};

}  // namespace saki::execution
