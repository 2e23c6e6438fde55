#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/json.h"
#include "core/se3.h"

/// What later stages know about the world: entities with geometry, pose estimates with covariance,
/// the observations behind them and a revision that changes whenever an estimate does
/// (paper §State used for motion generation: "scene estimates contain object identities, geometry,
/// poses and observation records in a common frame").
namespace saki::scene {

enum class Shape { kBox, kCylinder, kSphere };

/// A container's opening: a frame in the entity frame (origin at the opening's centre, z up out of
/// it) and its extents along the frame's x and y.
struct Opening {
  core::SE3 X_EO;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  ///< [m]
};

/// A named region of a surface, in the surface frame's (x, y) coordinates.
struct Region {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d size = Eigen::Vector2d::Zero();    ///< [m] extents along x and y
};

/// A board's working surface: a frame in the entity frame (origin at the surface's centre, z its
/// outward normal), its extents, and its marked regions.
struct Surface {
  core::SE3 X_ES;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  std::vector<Region> regions;
  const Region& region(std::string_view name) const;  ///< throws if absent
};

/// A revolute joint of an articulated entity (a door's or a lid's hinge), in the entity frame.
struct Hinge {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< [m] a point on the axis
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit; opening turns positively about it
  double open_angle = 0;                            ///< [rad] where it is fully open
};

/// A handle on an articulated entity: its frame in the entity frame and the hinge it turns about.
struct Handle {
  core::SE3 X_EH;
  Hinge hinge;
};

struct Geometry {
  Shape shape = Shape::kBox;
  Eigen::VectorXd size;  ///< box [x, y, z] extents, cylinder [radius, height], sphere [radius]
  std::optional<Opening> opening;  ///< containers (bin, basket, box, tray, kettle)
  std::optional<Surface> surface;  ///< boards
  std::optional<Handle> handle;    ///< doors
  std::optional<Hinge> lid_hinge;  ///< boxes with lids
};

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// One observation of an entity and what the estimator did with it.
struct ObservationRecord {
  double time = 0;        ///< [s]
  std::string source;     ///< e.g. "head_left", "initial"
  core::SE3 pose;         ///< the observed pose X_WE
  bool accepted = false;  ///< whether it changed the estimate
  std::string note;       ///< e.g. "outlier: 0.52 m from the estimate"
};

/// The pose estimate of an entity.
struct Estimate {
  core::SE3 pose;  ///< X_WE: the entity frame (its bounding box's centre) in the world
  /// Covariance of the pose error [x, y, z (m), rx, ry, rz (rad)], world-aligned.
  Matrix6d covariance = Matrix6d::Identity() * 1e-6;
  int revision = 0;  ///< changes whenever `pose` or `covariance` does
  std::vector<ObservationRecord> observations;
};

struct Entity {
  std::string id;          ///< unique, e.g. "bin_1"
  std::string class_name;  ///< "can", "bin", "board", ...
  Geometry geometry;
  Estimate estimate;

  /// Where the opening's centre is in the world; throws if the entity has none.
  core::SE3 OpeningPose() const;
  /// The surface frame in the world; throws if the entity has none.
  core::SE3 SurfacePose() const;
};

/// The scene (`*.scene.json`, format "saki.scene.v1").
class Scene {
 public:
  Scene() = default;
  explicit Scene(std::vector<Entity> entities);

  const std::vector<Entity>& entities() const { return entities_; }
  bool has(std::string_view id) const;
  /// The entity with this id; throws saki::Error listing the ids there are.
  const Entity& entity(std::string_view id) const;
  /// Entities of a class, in the scene's order.
  std::vector<const Entity*> OfClass(std::string_view class_name) const;

  /// Adds an entity (a newly confirmed object); throws saki::Error if its id is taken.
  void Add(Entity entity);
  /// Accepts a new estimate for `id` (a consistent observation): the pose and covariance change
  /// and the revision increases; the observation is recorded as accepted.
  void Update(std::string_view id, const core::SE3& pose, const Matrix6d& covariance,
              ObservationRecord record);
  /// Records an observation that did not change the estimate (occluded, ambiguous, an outlier).
  void Record(std::string_view id, ObservationRecord record);
  /// The (entity, revision) pairs of every entity, as a solve records what it consumed.
  std::vector<std::pair<std::string, int>> Revisions() const;

 private:
  Entity& Mutable(std::string_view id);
  std::vector<Entity> entities_;
};

inline constexpr const char* kSceneFormat = "saki.scene.v1";

/// Problems with a scene's meaning: unique ids, sizes matching the shape, symmetric covariances
/// with a non-negative diagonal, unit hinge axes, unique region names.
std::vector<core::json::Problem> CheckScene(const Scene& scene);
Scene ReadScene(const core::json::Document& doc);
Scene LoadScene(const std::filesystem::path& file);  ///< throws core::json::FileError
void SaveScene(const std::filesystem::path& file, const Scene& scene);
std::string SceneSchema();

}  // namespace saki::scene
