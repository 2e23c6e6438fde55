#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/se2.h"
#include "perception/track.h"
#include "scene/scene.h"

/// Set-downs beside a reference entity (paper §Bind roles to the scene: placement requires
/// clearance). A pour ends with the cup set down beside the tray it poured into; the layout map
/// that carries the pour to a new tray can bring that set-down onto the tray's rim. These helpers
/// find the horizontal shift that restores the demonstrated clearance while keeping the object on
/// the support it started on.
namespace saki::grounding {

/// An entity's footprint seen from above: a rectangle (half extents in the frame `pose`) or, when
/// `radius` > 0, a disk about its origin.
struct Footprint {
  core::SE2 pose;                                  ///< centre and heading, world
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  ///< [m] rectangle half extents
  double radius = 0;                               ///< [m] > 0: a disk
  double top = 0;                                  ///< [m] height of its top face

  /// Horizontal distance [m] from p to the footprint; 0 inside.
  double Gap(const Eigen::Vector2d& p) const;
  /// How far [m] p lies inside the footprint (negative outside): the distance to its boundary.
  double Depth(const Eigen::Vector2d& p) const;

  /// A scene entity's: boxes by their extents and yaw, cylinders and spheres as disks.
  static Footprint Of(const scene::Entity& e);
  /// A demonstration's static entity (a box).
  static Footprint Of(const perception::TrackEntity& e);
};

struct SetDownRequest {
  Eigen::Vector2d release = Eigen::Vector2d::Zero();  ///< the mapped release point (x, y)
  double object_radius = 0;                           ///< [m] the object's footprint radius
  Footprint reference;                                ///< what it must stay clear of
  double required_gap = 0;           ///< [m] between the object's footprint and the reference's
  std::optional<Footprint> support;  ///< where it must stay on (object_radius inside), if known
};

struct SetDownShift {
  bool found = false;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  ///< [m] add to the release (zero: clear)
  std::string reason;                               ///< why none was found
};

/// The smallest radial shift away from the reference's centre that gives the release the
/// required gap, trying directions turned up to ±90° from the radial one when the radial shift
/// would leave the support; `found` false (with the reason) when none keeps the object on it.
SetDownShift FindSetDownShift(const SetDownRequest& request);

}  // namespace saki::grounding
