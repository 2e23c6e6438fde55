#pragma once

// MJCF text for task objects, shared by the task worlds and the demonstration recorder.
#include <ostream>
#include <string>

#include <Eigen/Core>

#include "core/se3.h"
#include "sim/task_world.h"

namespace saki::sim {

/// "x y z" with 9 significant digits.
std::string Vec(const Eigen::Vector3d& v);
/// pos="..." quat="..." of a pose.
std::string PoseAttributes(const core::SE3& X);
/// The <body> of one object: a solid box, a cylinder, a ring of wall segments (optionally with a
/// bottom), a sphere, or an open container (a bottom and four walls); a free joint for free
/// objects, mocap="true" for mocap ones. Uses the material of WriteObjectMaterial.
void WriteObject(std::ostream& out, const TaskObject& o);
/// The <texture> and <material> of one object (a checker of its colour; speckled on request).
void WriteObjectMaterial(std::ostream& out, const TaskObject& o);

}  // namespace saki::sim
