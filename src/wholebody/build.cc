#include "wholebody/build.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "wholebody/collision.h"

namespace saki::wholebody {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using grounding::ArmTarget;
using grounding::Constrained;

namespace {

int ArmIndex(const robot::Model& model, skill::ArmChoice choice, const std::string& what) {
  if (choice == skill::ArmChoice::kAny) {
    throw Error(what + ": the arm must be left or right, not \"any\"");
  }
  const char* name = skill::ArmName(choice);
  for (std::size_t a = 0; a < model.arms().size(); ++a) {
    if (model.arms()[a].name == name) return static_cast<int>(a);
  }
  throw Error(what + ": the robot has no " + name + " arm (" + model.source() + ")");
}

const ArmTarget* TargetOf(const grounding::TargetSample& s, skill::ArmChoice arm) {
  for (const ArmTarget& t : s.tcp) {
    if (t.arm == arm) return &t;
  }
  return nullptr;
}

double Smooth01(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

// A TCP goal from a position, a full orientation or axis pairs (TCP-frame axis → world axis).
FrameGoal TcpGoal(int sample, robot::FrameIndex tcp, const Vector3d& position,
                  const std::optional<Matrix3d>& R_WE,
                  const std::vector<std::pair<Vector3d, Vector3d>>& axes, double r, double weight) {
  FrameGoal g;
  g.sample = sample;
  g.frame = tcp;
  g.term = Term::kTcp;
  g.weight = weight;
  g.in_frame[0] = Vector3d::Zero();
  g.target[0] = position;
  g.count = 1;
  if (R_WE) {
    g.in_frame[1] = r * Vector3d::UnitX();
    g.target[1] = position + r * R_WE->col(0);
    g.in_frame[2] = r * Vector3d::UnitY();
    g.target[2] = position + r * R_WE->col(1);
    g.count = 3;
  } else {
    for (const auto& [in_tcp, world] : axes) {
      if (g.count >= 4) break;
      g.in_frame[g.count] = r * in_tcp.normalized();
      g.target[g.count] = position + r * world.normalized();
      ++g.count;
    }
  }
  return g;
}

FrameGoal GoalFromArmTarget(int sample, robot::FrameIndex tcp, const ArmTarget& t, double r,
                            double weight) {
  std::optional<Matrix3d> R;
  std::vector<std::pair<Vector3d, Vector3d>> axes;
  if (t.constrained == Constrained::kFull && t.orientation) {
    R = t.orientation->normalized().toRotationMatrix();
  } else if (t.constrained == Constrained::kAxis && t.axis_in_tcp && t.axis_world) {
    axes.emplace_back(*t.axis_in_tcp, *t.axis_world);
  }
  return TcpGoal(sample, tcp, t.position, R, axes, r, weight);
}

}  // namespace

Eigen::Vector3d RestTcpInBase(const robot::Model& model, int arm) {
  return model.Pose(model.arms().at(arm).tcp, model.HomeConfiguration()).translation();
}

InvocationProblem BuildInvocationProblem(const robot::Model& model,
                                         const grounding::InvocationTargets& targets,
                                         const scene::Scene& scene, const Eigen::VectorXd& z_start,
                                         double base_yaw, const BuildOptions& options) {
  const std::string what = "whole-body problem for " + targets.invocation;
  SAKI_THROW_UNLESS(z_start.size() == model.nz() && z_start.allFinite(),
                    what + ": the start configuration must have " + std::to_string(model.nz()) +
                        " finite entries");
  SAKI_THROW_UNLESS(targets.samples.size() >= 2, what + ": needs at least two target samples");
  SAKI_THROW_UNLESS(
      options.approach_samples >= options.pregrasp_samples + 2 && options.pregrasp_samples >= 1,
      what + ": approach_samples must exceed pregrasp_samples by at least two");
  InvocationProblem out;
  out.arm = ArmIndex(model, targets.arm, what);
  if (targets.supporting_arm) out.supporting_arm = ArmIndex(model, *targets.supporting_arm, what);
  const robot::ArmDescription& arm = model.arms()[out.arm];
  Problem& P = out.problem;
  P.model = &model;
  P.dofs = {0, 1, 2};
  for (int i = 0; i < arm.dof(); ++i) P.dofs.push_back(arm.first_index + i);
  if (out.supporting_arm >= 0) {
    const robot::ArmDescription& other = model.arms()[out.supporting_arm];
    for (int i = 0; i < other.dof(); ++i) P.dofs.push_back(other.first_index + i);
  }
  std::sort(P.dofs.begin(), P.dofs.end());
  P.weights = options.weights;
  P.clearance_margin = options.clearance_margin;
  P.posture = model.HomeConfiguration();
  for (int i = 3; i < model.nz(); ++i) P.posture[i] = model.HomeConfiguration()[i];

  const int A = options.approach_samples, Pn = options.pregrasp_samples;
  const int M = static_cast<int>(targets.samples.size());
  const bool release = targets.terminal_gripper == skill::GripperIntent::kRelease;
  const int R = release ? options.retreat_samples : 0;
  const int K = A + M + R;
  out.first_transport = A;
  out.last_transport = A + M - 1;
  out.progress.assign(K, 0.0);

  // Manipulating-arm TCP targets of the transport, and the object points.
  std::vector<const ArmTarget*> tcp(M);
  for (int j = 0; j < M; ++j) {
    tcp[j] = TargetOf(targets.samples[j], targets.arm);
    if (tcp[j] == nullptr) {
      throw Error(what + ": target sample " + std::to_string(j) +
                  " (s = " + std::to_string(targets.samples[j].s) + ") has no TCP target for the " +
                  arm.name + " arm");
    }
  }
  const core::SE3 X_EO = targets.grasp_X_OE.Inverse();
  const double r = options.axis_radius;

  // --- timing ------------------------------------------------------------------------------------
  const Vector3d p_rest = RestTcpInBase(model, out.arm);
  const Matrix3d R_yaw = Eigen::AngleAxisd(base_yaw, Vector3d::UnitZ()).toRotationMatrix();
  auto base_under = [&](const Vector3d& tcp_world) {
    const Vector3d b = tcp_world - R_yaw * p_rest;
    return Eigen::Vector3d(b.x(), b.y(), base_yaw);
  };
  // Base guess over the transport: under the TCP path, smoothed.
  std::vector<Vector3d> base_guess(M);
  for (int j = 0; j < M; ++j) {
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    for (int d = -4; d <= 4; ++d) {
      const int i = std::clamp(j + d, 0, M - 1);
      sum += base_under(tcp[i]->position);
      ++count;
    }
    base_guess[j] = sum / count;
  }
  const Vector3d base_start(z_start[0], z_start[1], z_start[2]);
  // Yaw of the guess: nearest to the start's heading modulo 2π.
  for (Vector3d& b : base_guess) {
    b.z() = base_start.z() + std::remainder(b.z() - base_start.z(), 2 * std::numbers::pi);
  }
  const double travel = (base_guess.front().head<2>() - base_start.head<2>()).norm() +
                        0.3 * std::abs(base_guess.front().z() - base_start.z());
  const double t_free = std::max(1.5, travel / options.approach_speed);
  const double t_pre = std::max(0.5, options.pregrasp_distance / options.final_approach_speed);
  P.t.assign(K, 0.0);
  for (int k = 1; k <= A - Pn; ++k) P.t[k] = t_free * k / (A - Pn);
  for (int k = A - Pn + 1; k <= A; ++k) P.t[k] = t_free + t_pre * (k - (A - Pn)) / Pn;
  for (int j = 1; j < M; ++j) {
    const double dt =
        (targets.samples[j].t_source - targets.samples[j - 1].t_source) * options.time_scale;
    P.t[A + j] = P.t[A + j - 1] + std::max(dt, 1e-3);
  }
  const double retreat_length =
      options.retreat_distance + (targets.set_down ? options.retreat_back : 0.0);
  const double t_retreat = std::max(0.4, retreat_length / options.final_approach_speed);
  for (int i = 1; i <= R; ++i) P.t[A + M - 1 + i] = P.t[A + M - 1] + t_retreat * i / R;

  // --- initial guess -----------------------------------------------------------------------------
  const Eigen::VectorXd home = model.HomeConfiguration();
  Eigen::VectorXd stow = home;
  std::vector<int> idle;  // z entries of the arms that are not variables
  for (const robot::ArmDescription& a : model.arms()) {
    stow.segment(a.first_index, a.dof()) = a.stow;
    if (!options.stow_idle_arms) continue;
    for (int i = 0; i < a.dof(); ++i) {
      if (!std::binary_search(P.dofs.begin(), P.dofs.end(), a.first_index + i)) {
        idle.push_back(a.first_index + i);
      }
    }
  }
  P.z_init.assign(K, z_start);
  for (int k = 1; k < K; ++k) {
    Eigen::VectorXd& z = P.z_init[k];
    Vector3d b;
    double arm_blend = 1.0;
    if (k < A) {
      const double u = Smooth01(static_cast<double>(k) / (A - Pn));
      b = base_start + u * (base_guess.front() - base_start);
      arm_blend = u;
    } else if (k < A + M) {
      b = base_guess[k - A];
    } else {
      b = base_guess.back();
    }
    z[0] = b.x();
    z[1] = b.y();
    z[2] = b.z();
    for (int i = 0; i < P.n(); ++i) {
      const int d = P.dofs[i];
      if (d >= 3) z[d] = z_start[d] + arm_blend * (home[d] - z_start[d]);
    }
    // Idle arms: not variables; their entries are the path they follow (retimed with the rest).
    for (int d : idle) z[d] = z_start[d] + arm_blend * (stow[d] - z_start[d]);
  }
  for (int k = 0; k < K; ++k) {
    out.progress[k] = k < A       ? -1.0 + static_cast<double>(k) / A
                      : k < A + M ? targets.samples[k - A].s
                                  : 1.0 + static_cast<double>(k - (A + M - 1)) / std::max(R, 1);
  }

  // --- goals
  // ---------------------------------------------------------------------------------------
  const robot::FrameIndex tcp_frame = arm.tcp;
  const ArmTarget& grasp = *tcp[0];
  const Vector3d approach_W = targets.grasp_approach.normalized();
  // The approach direction in the TCP frame, from the grasp's orientation where it is known, else
  // from the attachment (approach_O is in the object frame).
  std::vector<std::pair<Vector3d, Vector3d>> approach_axes;
  std::optional<Matrix3d> R_grasp;
  if (grasp.constrained == Constrained::kFull && grasp.orientation) {
    R_grasp = grasp.orientation->normalized().toRotationMatrix();
  } else {
    if (grasp.constrained == Constrained::kAxis && grasp.axis_in_tcp && grasp.axis_world) {
      approach_axes.emplace_back(*grasp.axis_in_tcp, *grasp.axis_world);
    }
    // The TCP approaches along its own z axis (the gripper's approach axis); with an axis
    // constraint parallel to it the two agree and the spin stays free.
    const Vector3d approach_E = Vector3d::UnitZ();
    approach_axes.emplace_back(approach_E, approach_W);
  }
  // Where the object's origin sits in the TCP frame once grasped. Off the TCP (a rim grasp) it
  // also fixes the spin about the approach axis that a symmetric object leaves free: the straight
  // final approach carries it, so the fingers arrive turned as they will grasp instead of turning
  // about the TCP beside the object.
  const Vector3d object_in_tcp = X_EO.translation();
  const Vector3d to_object = targets.samples.front().position - grasp.position;
  const bool spin_from_object = !R_grasp && object_in_tcp.norm() > 1e-3 &&
                                to_object.norm() > 1e-3 && options.guide_weight > 0;
  const int G = options.guide_weight > 0 ? std::clamp(options.guide_samples, 0, A - Pn - 1) : 0;
  for (int i = -G; i < Pn; ++i) {  // guided free approach, pre-grasp (i = 0) to the grasp
    const int k = A - Pn + i;
    const double back = i < 0 ? options.pregrasp_distance * (1.0 - static_cast<double>(i) / G)
                              : options.pregrasp_distance * (1.0 - static_cast<double>(i) / Pn);
    FrameGoal g = TcpGoal(k, tcp_frame, grasp.position - back * approach_W, R_grasp, approach_axes,
                          r, i < 0 ? options.guide_weight : options.tcp_weight);
    if (i < 0) g.term = Term::kApproachGuide;
    // The spin: an axis pair (the TCP → object direction at the axis radius), part of a line
    // guide; over the straight final approach a guide of its own, since with the pre-grasp's full
    // weight it overconstrains the approach at the edge of reach.
    FrameGoal spin = g;
    if (spin_from_object) {
      spin.term = Term::kApproachGuide;
      spin.weight = options.guide_weight;
      spin.count = 2;
      spin.in_frame[1] = r * object_in_tcp.normalized();
      spin.target[1] = g.target[0] + r * to_object.normalized();
      if (i < 0 && g.count < static_cast<int>(g.in_frame.size())) {
        g.in_frame[g.count] = spin.in_frame[1];
        g.target[g.count] = spin.target[1];
        ++g.count;
      }
    }
    P.goals.push_back(g);
    out.goal_target_sample.push_back(-1);
    if (i >= 0 && spin_from_object) {
      P.goals.push_back(spin);
      out.goal_target_sample.push_back(-1);
    }
  }
  // The grasp itself carries the approach axis too, so the TCP arrives as it approached.
  P.goals.push_back(
      TcpGoal(A, tcp_frame, grasp.position, R_grasp, approach_axes, r, options.tcp_weight));
  out.goal_target_sample.push_back(0);
  for (int j = 0; j < M; ++j) {
    const grounding::TargetSample& s = targets.samples[j];
    FrameGoal g;
    g.sample = A + j;
    g.frame = tcp_frame;
    g.term = Term::kObject;
    g.weight = options.object_weight;
    g.in_frame[0] = X_EO.translation();
    g.target[0] = s.position;
    g.count = 1;
    if (s.constrained == Constrained::kFull && s.orientation) {
      const Matrix3d R_WO = s.orientation->normalized().toRotationMatrix();
      g.in_frame[1] = X_EO * Vector3d(r * Vector3d::UnitX());
      g.target[1] = s.position + r * R_WO.col(0);
      g.in_frame[2] = X_EO * Vector3d(r * Vector3d::UnitY());
      g.target[2] = s.position + r * R_WO.col(1);
      g.count = 3;
    } else if (s.constrained == Constrained::kAxis && s.axis) {
      g.in_frame[1] = X_EO * Vector3d(r * targets.object_axis.normalized());
      g.target[1] = s.position + r * s.axis->normalized();
      g.count = 2;
    }
    P.goals.push_back(g);
    out.goal_target_sample.push_back(j);
    if (out.supporting_arm >= 0) {
      if (const ArmTarget* support = TargetOf(s, *targets.supporting_arm)) {
        P.goals.push_back(GoalFromArmTarget(A + j, model.arms()[out.supporting_arm].tcp, *support,
                                            r, options.tcp_weight));
        out.goal_target_sample.push_back(j);
      }
    }
  }
  if (R > 0) {
    // Retreat: straight up from the release, or, after a set-down, back first: the TCP-frame
    // point `back` ahead along the approach axis stays on the release point (so the TCP has
    // backed off along its own approach, whatever spin the solve chose), then up. The gripper
    // keeps the release's orientation (the object axis it held stays where it was; the last
    // sample that constrains one, when the release's own is unobserved): free, it rolled and
    // swung its open fingers through a cup it had just set down (S5 seed 15).
    const ArmTarget* oriented = tcp.back();
    for (auto it = tcp.rbegin(); it != tcp.rend(); ++it) {
      if ((*it)->constrained != Constrained::kNone) {
        oriented = *it;
        break;
      }
    }
    ArmTarget held = *oriented;  // its orientation, at the retreat's positions
    const Vector3d release_at = tcp.back()->position;
    const double back_total = targets.set_down ? options.retreat_back : 0.0;
    for (int i = 1; i <= R; ++i) {
      const double u = static_cast<double>(i) / R;
      const double back = back_total > 0 ? back_total * Smooth01(std::min(1.0, 2 * u)) : 0.0;
      const double up =
          options.retreat_distance * Smooth01(back_total > 0 ? std::max(0.0, 2 * u - 1) : u);
      held.position = release_at + Vector3d(0, 0, up);
      FrameGoal g = GoalFromArmTarget(A + M - 1 + i, tcp_frame, held, r, options.tcp_weight);
      g.allowance = options.retreat_allowance * u;
      g.angle_allowance = options.retreat_angle_allowance * u;
      // The held point is `back` ahead of the TCP; the orientation points keep their offsets
      // from it (only directions matter).
      for (int p = g.count - 1; p >= 0; --p) g.in_frame[p] += Vector3d(0, 0, back);
      P.goals.push_back(g);
      out.goal_target_sample.push_back(-1);
    }
  }
  std::stable_sort(P.goals.begin(), P.goals.end(),
                   [](const FrameGoal& a, const FrameGoal& b) { return a.sample < b.sample; });

  // --- gripper events
  // ------------------------------------------------------------------------------
  out.gripper.push_back({0, out.arm, arm.max_opening});
  out.gripper.push_back({A, out.arm, 0.0});
  if (release) out.gripper.push_back({A + M - 1, out.arm, arm.max_opening});
  if (out.supporting_arm >= 0) {
    const robot::ArmDescription& other = model.arms()[out.supporting_arm];
    for (const grounding::ScheduleEvent& e : targets.schedule) {
      if (e.kind != skill::ContactEventKind::kSupportBegin &&
          e.kind != skill::ContactEventKind::kSupportEnd) {
        continue;
      }
      int j = 0;
      while (j + 1 < M && targets.samples[j].s < e.s - 1e-12) ++j;
      const bool begin = e.kind == skill::ContactEventKind::kSupportBegin;
      out.gripper.push_back({A + j, out.supporting_arm, begin ? 0.0 : other.max_opening});
    }
    out.gripper.insert(out.gripper.begin() + 1, {0, out.supporting_arm, other.max_opening});
  }
  std::stable_sort(
      out.gripper.begin(), out.gripper.end(),
      [](const GripperEvent& a, const GripperEvent& b) { return a.sample < b.sample; });

  // --- clearance
  // -----------------------------------------------------------------------------------
  const RobotCollision collision = RobotCollisionModel(model);
  P.spheres = collision.spheres;
  P.body_boxes = collision.body_boxes;
  P.self_pairs = collision.self_pairs;
  // The manipulated entity moves with the gripper, so it is an obstacle only over the free
  // approach: it is the one bound to
  // the role the schedule attaches (wherever its estimate is now — a replan after the grasp sees
  // it in the gripper), else the entity at the start anchor.
  std::string manipulated;
  for (const grounding::ScheduleEvent& e : targets.schedule) {
    if (e.kind != skill::ContactEventKind::kAttach || !manipulated.empty()) continue;
    for (const assembly::Binding& b : targets.bindings) {
      if (b.role == e.role) manipulated = b.entity;
    }
  }
  for (const assembly::Binding& b : targets.bindings) {
    if (manipulated.empty() && scene.has(b.entity) &&
        (scene.entity(b.entity).estimate.pose.translation() - targets.anchors.a).norm() < 1e-9) {
      manipulated = b.entity;
    }
  }
  // How far each arm's gripper reaches from its TCP: the farthest surface of its gripper
  // group's spheres (the finger pads' tips at the open width, 3.5 cm past the TCP).
  std::vector<double> gripper_extent(model.arms().size(), 0.0);
  {
    const Eigen::VectorXd z_home = model.HomeConfiguration();
    for (std::size_t a = 0; a < model.arms().size(); ++a) {
      const int group =
          model.arms()[a].name == "left" ? Problem::kGroupLeftGripper : Problem::kGroupRightGripper;
      const core::SE3 X_WT = model.Pose(model.arms()[a].tcp, z_home);
      for (const Sphere& sphere : P.spheres) {
        if (sphere.group != group) continue;
        const Vector3d c = model.Pose(sphere.body, z_home) * sphere.center;
        gripper_extent[a] =
            std::max(gripper_extent[a], (c - X_WT.translation()).norm() + sphere.radius);
      }
    }
  }
  // Problem samples [lo, hi] over which an arm's gripper comes within contact_reach of a box
  // at its TCP targets (lo > hi: never): targets within contact_reach plus the gripper's extent
  // from its TCP. A range that starts at the grasp extends back over the straight final
  // approach, one that ends at the release over the retreat: there the gripper works at the
  // entity (a table under a grasp, a container it releases into). Elsewhere the entity
  // constrains the gripper like any other part.
  const int K_all = P.K(), A_first = out.first_transport, A_last = out.last_transport;
  auto near_targets = [&](const Box& box, skill::ArmChoice which) {
    const Matrix3d Rb = box.pose.rotation().matrix();
    const int arm_index = ArmIndex(model, which, targets.invocation);
    const Vector3d reach =
        box.half_size + Vector3d::Constant(options.contact_reach + gripper_extent[arm_index]);
    int lo = K_all, hi = -1;
    for (std::size_t j = 0; j < targets.samples.size(); ++j) {
      const ArmTarget* t = TargetOf(targets.samples[j], which);
      if (t == nullptr) continue;
      const Vector3d local = Rb.transpose() * (t->position - box.pose.translation());
      if ((local.cwiseAbs().array() <= reach.array()).all()) {
        lo = std::min(lo, A_first + static_cast<int>(j));
        hi = std::max(hi, A_first + static_cast<int>(j));
      }
    }
    if (hi < 0) return std::pair<int, int>{K_all, -1};
    if (lo == A_first) lo = std::max(0, A_first - options.pregrasp_samples);
    if (hi == A_last) hi = K_all - 1;
    return std::pair<int, int>{lo, hi};
  };
  const bool left = model.arms()[out.arm].name == "left";
  const unsigned own_gripper =
      1u << (left ? Problem::kGroupLeftGripper : Problem::kGroupRightGripper);
  const unsigned other_gripper =
      1u << (left ? Problem::kGroupRightGripper : Problem::kGroupLeftGripper);
  // The entity the grasped object stands on: the box whose footprint holds the grasp's object
  // position and whose top is at most kSupportBelow under it (the nearest such top).
  constexpr double kSupportBelow = 0.25;  // [m]
  std::string support;
  if (!manipulated.empty()) {
    double best_gap = kSupportBelow;
    for (const scene::Entity& e : scene.entities()) {
      if (e.id == manipulated || e.geometry.shape != scene::Shape::kBox) continue;
      const Matrix3d Re = e.estimate.pose.rotation().matrix();
      const Vector3d half = 0.5 * e.geometry.size.head<3>();
      const Vector3d local = Re.transpose() * (targets.anchors.a - e.estimate.pose.translation());
      const double gap = local.z() - half.z();
      if (std::abs(local.x()) <= half.x() && std::abs(local.y()) <= half.y() && gap >= 0 &&
          gap < best_gap) {
        best_gap = gap;
        support = e.id;
      }
    }
  }
  const int free_last = A - options.pregrasp_samples - 1;  // the last free-approach sample
  for (const scene::Entity& e : scene.entities()) {
    const bool is_manipulated = e.id == manipulated;
    if (is_manipulated && options.pregrasp_samples >= A) continue;
    Box box;
    box.pose = e.estimate.pose;
    box.name = e.id;
    const Eigen::VectorXd& size = e.geometry.size;
    switch (e.geometry.shape) {
      case scene::Shape::kBox:
        box.half_size = 0.5 * Vector3d(size[0], size[1], size[2]);
        break;
      case scene::Shape::kCylinder:
        box.half_size = Vector3d(size[0], size[0], 0.5 * size[1]);
        break;
      case scene::Shape::kSphere:
        box.half_size = Vector3d::Constant(size[0]);
        break;
    }
    if (is_manipulated) {
      // Until the pre-grasp the object is in the way like any entity (the free approach must not
      // swing the fingers through it); from the straight final approach on the gripper closes in
      // on it, and after the grasp it moves with the gripper.
      box.last_sample = A - options.pregrasp_samples - 1;
      P.obstacles.push_back(box);
      continue;
    }
    // The supporting arm holds still next to its support through the support interval.
    if (targets.supporting_arm && near_targets(box, *targets.supporting_arm).second >= 0) {
      box.ignore_groups |= other_gripper;
    }
    if (e.id == support && options.support_approach_margin > 0 && free_last >= 0) {
      // Its free-approach piece keeps the gripper farther off; the rest follows as below.
      Box approach = box;
      approach.last_sample = free_last;
      approach.extra_margin = options.support_approach_margin;
      approach.extra_margin_groups = own_gripper;
      P.obstacles.push_back(approach);
      box.first_sample = free_last + 1;
    }
    const auto [lo, hi] = near_targets(box, targets.arm);
    if (hi < 0) {
      P.obstacles.push_back(box);
      continue;
    }
    // Up to three pieces: constrained before, exempt for the gripper within, constrained after.
    Box part = box;
    if (lo > box.first_sample) {
      part.last_sample = lo - 1;
      P.obstacles.push_back(part);
    }
    part.first_sample = std::max(lo, box.first_sample);
    part.last_sample = hi;
    part.ignore_groups |= own_gripper;
    P.obstacles.push_back(part);
    if (hi < K_all - 1) {
      part = box;
      part.first_sample = hi + 1;
      part.last_sample = K_all - 1;
      P.obstacles.push_back(part);
    }
  }

  // --- view
  // ----------------------------------------------------------------------------------------
  if (options.view && !model.cameras().empty()) {
    int first = -1, last = -1;
    for (const grounding::PhaseMark& ph : targets.phases) {
      if (ph.rule != skill::MotionRule::kAdjustable) continue;
      for (int j = 0; j < M; ++j) {
        const double s = targets.samples[j].s;
        if (s >= ph.s_begin && s <= ph.s_end) {
          if (first < 0) first = A + j;
          last = A + j;
        }
      }
    }
    if (first >= 0) {
      const std::string& cam =
          model.stereo_pair()[0].empty() ? model.cameras()[0].name : model.stereo_pair()[0];
      P.view = ViewGoal{first, last, model.camera(cam).frame, targets.anchors.g, 0.05};
    }
  }
  P.fixed_prefix = 1;
  P.Validate();
  return out;
}

}  // namespace saki::wholebody
