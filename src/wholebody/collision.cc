#include "wholebody/collision.h"

#include <algorithm>
#include <cmath>

namespace saki::wholebody {

using Eigen::Vector3d;

namespace {

// Centres along a segment of half-length `half` (about `centre`, along `axis`) for spheres of
// radius r: spaced at most r apart, ends included.
std::vector<Vector3d> Chain(const Vector3d& centre, const Vector3d& axis, double half, double r) {
  const int count = std::max(2, static_cast<int>(std::ceil(2.0 * half / r)) + 1);
  std::vector<Vector3d> out;
  for (int i = 0; i < count; ++i) {
    out.push_back(centre + axis * (-half + 2.0 * half * i / (count - 1)));
  }
  return out;
}

}  // namespace

RobotCollision RobotCollisionModel(const robot::Model& model) {
  RobotCollision out;
  const Eigen::VectorXd home = model.HomeConfiguration();
  for (const robot::CollisionGeom& geom : model.collision_geoms()) {
    const auto dofs = model.frame_dofs(geom.body);
    // Which arm, and how many of its joints the body moves with.
    int arm_index = -1, joints = 0;
    for (std::size_t a = 0; a < model.arms().size(); ++a) {
      const robot::ArmDescription& arm = model.arms()[a];
      int count = 0;
      for (int d : dofs) count += d >= arm.first_index && d < arm.first_index + arm.dof();
      if (count > 0) arm_index = static_cast<int>(a), joints = count;
    }
    int group = Problem::kGroupBody;
    if (arm_index >= 0) {
      const bool left = arm_index == 0;
      const int dof = model.arms()[arm_index].dof();
      group = joints == dof ? (left ? Problem::kGroupLeftGripper : Problem::kGroupRightGripper)
              : joints < 3  ? (left ? Problem::kGroupLeftShoulder : Problem::kGroupRightShoulder)
                            : (left ? Problem::kGroupLeftArm : Problem::kGroupRightArm);
    }
    const Vector3d c = geom.X_BG.translation();
    const Eigen::Matrix3d R = geom.X_BG.rotation().matrix();
    auto add = [&](const Vector3d& centre, double radius, const std::string& name) {
      out.spheres.push_back({geom.body, centre, radius, group, name});
    };
    using Shape = robot::CollisionGeom::Shape;
    if (group == Problem::kGroupBody &&
        (geom.shape == Shape::kBox || geom.shape == Shape::kCylinder)) {
      // Rigid to the base: a box in the base frame, and spheres along its longest axis.
      const Vector3d half = geom.shape == Shape::kBox
                                ? geom.size
                                : Vector3d(geom.size[0], geom.size[0], geom.size[1]);
      const core::SE3 X_WB_home = model.Pose(geom.body, home);  // base at the origin
      Box box;
      box.pose = X_WB_home * geom.X_BG;
      box.half_size = half;
      box.name = geom.name;
      box.ignore_groups = (1u << Problem::kGroupBody) | (1u << Problem::kGroupLeftShoulder) |
                          (1u << Problem::kGroupRightShoulder);
      out.body_boxes.push_back(box);
      // Against scene boxes: spheres of the smallest half size r on the perimeter of a grid in
      // the plane of the two larger axes, inset by 0.7 r, at most r apart: the box's faces
      // normal to that plane lie inside the spheres (within 0.3 r), its corners at mid-plane
      // too, so a wall the box meets face-on is seen (a chain along one axis missed the
      // chassis's corners by up to 10 cm).
      int small = 0;
      half.minCoeff(&small);
      const int a1 = (small + 1) % 3, a2 = (small + 2) % 3;
      const double r = std::max(half[small], 1e-3);
      const double e1 = std::max(0.0, half[a1] - 0.7 * r), e2 = std::max(0.0, half[a2] - 0.7 * r);
      const int n1 = std::max(1, static_cast<int>(std::ceil(2 * e1 / r))) + 1;
      const int n2 = std::max(1, static_cast<int>(std::ceil(2 * e2 / r))) + 1;
      for (int i = 0; i < n1; ++i) {
        for (int j = 0; j < n2; ++j) {
          if (i != 0 && i != n1 - 1 && j != 0 && j != n2 - 1) continue;  // perimeter only
          const double u = -e1 + 2 * e1 * i / (n1 - 1), v = -e2 + 2 * e2 * j / (n2 - 1);
          add(c + R.col(a1) * u + R.col(a2) * v, r, geom.name);
        }
      }
      continue;
    }
    switch (geom.shape) {
      case Shape::kSphere:
        add(c, geom.size[0], geom.name);
        break;
      case Shape::kCapsule:
      case Shape::kCylinder:
        for (const Vector3d& p : Chain(c, R.col(2), geom.size[1], geom.size[0])) {
          add(p,
              geom.shape == Shape::kCapsule ? geom.size[0]
                                            : std::hypot(geom.size[0], 0.5 * geom.size[0]),
              geom.name);
        }
        break;
      case Shape::kBox: {
        // A chain along the longest axis with the cross-section's half diagonal as radius
        // (tighter than one bounding sphere: a finger pad is 2 cm thick, not 8 cm).
        int axis = 0;
        geom.size.maxCoeff(&axis);
        Vector3d rest = geom.size;
        rest[axis] = 0;
        const double r = rest.norm();
        Vector3d centre = c;
        double half = std::max(0.0, geom.size[axis] - r);
        // A finger's pad slides outward as the gripper opens: model it at the end of its
        // travel (the widest the fingers get). Its chain runs to the pad's ends: ending r short
        // of them, as for the links, left the tip's corners up to 8 mm outside the spheres (a
        // fingertip passes nearest to a table).
        if (!geom.slide_joint.empty()) {
          centre += geom.slide_axis * geom.slide_max;
          half = geom.size[axis];
        }
        for (const Vector3d& p : Chain(centre, R.col(axis), half, std::max(r, 1e-3))) {
          add(p, r, geom.name);
        }
        break;
      }
      case Shape::kOther:
        add(c, geom.size.maxCoeff(), geom.name);
        break;
    }
  }
  std::stable_sort(out.spheres.begin(), out.spheres.end(),
                   [](const Sphere& a, const Sphere& b) { return a.body.value < b.body.value; });
  auto is = [](const Sphere& s, int arm_group, int gripper_group) {
    return s.group == arm_group || s.group == gripper_group;
  };
  for (std::size_t i = 0; i < out.spheres.size(); ++i) {
    if (!is(out.spheres[i], Problem::kGroupLeftArm, Problem::kGroupLeftGripper)) continue;
    for (std::size_t j = 0; j < out.spheres.size(); ++j) {
      if (is(out.spheres[j], Problem::kGroupRightArm, Problem::kGroupRightGripper)) {
        out.self_pairs.push_back({static_cast<int>(i), static_cast<int>(j)});
      }
    }
  }
  return out;
}

}  // namespace saki::wholebody
