#pragma once

#include <array>
#include <vector>

#include "robot/model.h"
#include "wholebody/problem.h"

namespace saki::wholebody {

/// The robot's collision geometry for clearance costs, derived from its MJCF collision geoms
/// (robot::Model::collision_geoms): spheres for whatever moves with an arm (spheres as they are,
/// capsules and cylinders as chains of spheres along their axis, boxes as chains along their
/// longest axis with the cross-section's half diagonal as radius; finger pads at the open
/// gripper's width), and
/// for the parts rigid to the base both boxes in the base frame (exact distances to the arms'
/// spheres) and, against scene boxes, a ring of spheres around each box in the plane of its two
/// larger axes (its faces within 0.3 of its smallest half size).
///
/// Groups: Problem::kGroupBody for parts rigid to the base; an arm's gripper group for geoms on
/// bodies that move with all of that arm's joints; its shoulder group for fewer than three of its
/// joints (these do not test against the body boxes: they sit next to the torso by construction);
/// its arm group otherwise.
struct RobotCollision {
  std::vector<Sphere> spheres;                 ///< sorted by body
  std::vector<Box> body_boxes;                 ///< base frame
  std::vector<std::array<int, 2>> self_pairs;  ///< left arm and gripper × right arm and gripper
};

RobotCollision RobotCollisionModel(const robot::Model& model);

}  // namespace saki::wholebody
