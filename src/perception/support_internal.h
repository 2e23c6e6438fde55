#pragma once

// Solid entities and standing on them (docs/perception.md, steps 4 and 9), shared by recover.cc
// and its tests. Include only from perception/*.cc and the module's tests.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/se3.h"
#include "perception/recover.h"
#include "perception/track.h"

namespace saki::perception::internal {

/// A static entity the object cannot pass through (RecoverOptions::solid_classes, by default a
/// table): its box, fitted before the object.
struct Solid {
  core::SE3 X_EW;                                  ///< world to the entity's box frame
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< half extents
  std::string id;                                  ///< the entity's
  std::optional<double> top;  ///< [m] the height of its top surface, when horizontal (a table)

  /// How deep a world point lies inside the box (≤ 0: outside).
  double Depth(const Eigen::Vector3d& p_W) const {
    const Eigen::Vector3d q = X_EW * p_W;
    return (half - q.cwiseAbs()).minCoeff();
  }
};

/// A measured frame's object stands on a solid's top when, turned level (a box on the face whose
/// normal points most downward, a cylinder upright or on its side; each within kLevelTilt), its
/// lowest point lies within kLevelGap of the top, over the solid's footprint and over no other
/// upright entity's (a basket or tray on the table: the object is in it). It is then turned
/// level about its centre, its centre left where it was fitted. Why: an object still on the
/// table, or lifted less than a centimetre, cannot tilt without its centre rising, while its
/// fits under the approaching hand tilt with the depth's noise (wiping seed 15: up to 8.6°, all
/// of it tilt, the eraser still at rest in the truth).
inline constexpr double kLevelGap = 0.01;   // [m]
inline constexpr double kLevelTilt = 0.35;  // [rad]

/// The rotation of the object at (R_WO, p_WO) turned level on one of `solids` as above; none
/// when it does not stand on one.
std::optional<Eigen::Matrix3d> LevelOnSupport(const ObjectShape& shape, const Eigen::Matrix3d& R_WO,
                                              const Eigen::Vector3d& p_WO,
                                              const std::vector<Solid>& solids,
                                              const std::vector<TrackEntity>& entities);

/// Turns every measured frame of `frames` (a box's full rotation, a cylinder's axis) that
/// stands on one of `solids` level (LevelOnSupport); counts those it turned (not those level
/// already). `entities`: the recording's entities, the solids among them (by id) and the
/// others, whose footprints rule a support out.
LevelledOnSupport LevelOnSupports(const ObjectShape& shape, const std::vector<Solid>& solids,
                                  const std::vector<TrackEntity>& entities,
                                  std::vector<TrackFrame>& frames);

}  // namespace saki::perception::internal
