#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "grounding/targets.h"
#include "robot/model.h"
#include "scene/scene.h"
#include "wholebody/problem.h"

namespace saki::wholebody {

struct BuildOptions {
  double time_scale = 1.0;          ///< robot seconds per demonstration second over the transport
  int approach_samples = 20;        ///< from the start to the grasp, the grasp excluded
  int pregrasp_samples = 6;         ///< of those, the straight final approach
  double pregrasp_distance = 0.10;  ///< [m] back along the approach direction
  /// Approach guides (Term::kApproachGuide, weak and not measured): the last `guide_samples`
  /// free-approach samples are pulled onto the approach line from twice the pre-grasp distance
  /// in, and where the grasp leaves the spin about the approach axis free (a rim grasp of a
  /// symmetric object) the straight final approach is pulled to the grasp's spin (the fingers
  /// arrive turned as they will close instead of turning beside the object). guide_weight [1/m]
  /// 0 turns both off; guide_samples 0 only the line guides.
  int guide_samples = 3;
  double guide_weight = 10;
  double approach_speed = 0.4;        ///< [m/s] nominal, for timing the free approach
  double final_approach_speed = 0.1;  ///< [m/s] nominal, pre-grasp to grasp and retreat
  int retreat_samples = 6;            ///< after a release
  double retreat_distance = 0.08;     ///< [m] up from the release
  /// [m] after a set-down (InvocationTargets::set_down), first back along the TCP's own approach
  /// axis, whatever spin the solve chose, before the lift (the palm does not drag the object)
  double retreat_back = 0.06;
  /// [m, rad] how far the retreat's last TCP target may be missed, in position and in
  /// orientation, beyond the solve's tolerances (FrameGoal::allowance; linearly less before, none
  /// at the release): its first samples take the fingers off what they released, the rest only
  /// take them clear. A release at the edge of reach (L1's tape into the basket on the far table)
  /// leaves the arm about a centimetre short of rising the whole retreat_distance straight up, and
  /// 0.11 rad turned, unless the chassis drives into the table.
  double retreat_allowance = 0.015;
  double retreat_angle_allowance = 0.15;
  double object_weight = 300;  ///< [1/m] object point residuals
  double tcp_weight = 300;     ///< [1/m] TCP point residuals
  double axis_radius = 0.2;    ///< [m] object-frame distance of the points that carry orientation
  bool view = true;            ///< turn the head camera toward the destination during transfer
  /// An arm that neither manipulates nor supports moves from where it starts to its stow posture
  /// (robot::ArmDescription::stow) over the free approach and holds it; otherwise it stays where
  /// it started (at home its gripper hangs at table height ahead of the chassis). Turn off while
  /// that arm holds something.
  bool stow_idle_arms = true;
  Weights weights;
  double clearance_margin = 0.03;
  /// [m] an entity that an arm's TCP targets come this close to (a container it releases into,
  /// a board it wipes) does not constrain that arm's gripper; farther ones (the table under a
  /// grasped can) do.
  double contact_reach = 0.03;
  /// [m] added to the clearance margin of the arm's gripper against the entity the grasped
  /// object stands on (the box whose top is under it), over the free approach: a side grasp low
  /// on a can or cup brings the fingers within 1-2 cm of the table, and on the way there the
  /// real arm runs 1-2 cm below its plan and the table's estimate is a centimetre off, so a
  /// fingertip caught the table's edge (S5: most drops). From the pre-grasp on the usual margin.
  double support_approach_margin = 0.02;
};

/// A gripper command at a sample (timed when the path is retimed).
struct GripperEvent {
  int sample = 0;
  int arm = 0;         ///< index into Model::arms()
  double opening = 0;  ///< [m]
};

/// The problem for one invocation and how its samples relate to the targets.
struct InvocationProblem {
  Problem problem;
  int arm = 0;                          ///< manipulating arm (index into Model::arms())
  int supporting_arm = -1;              ///< or −1
  int first_transport = 0;              ///< sample of s = 0 (the grasp)
  int last_transport = 0;               ///< sample of s = 1
  std::vector<double> progress;         ///< s per sample (< 0 approach, > 1 retreat)
  std::vector<GripperEvent> gripper;    ///< in sample order
  std::vector<int> goal_target_sample;  ///< per goal: index into targets.samples, or −1
};

/// The TCP position in the base frame with the arm at its rest posture.
Eigen::Vector3d RestTcpInBase(const robot::Model& model, int arm);

/// Builds the problem of one invocation's targets for a robot starting at `z_start`, with the
/// initial guess placing the base at heading `base_yaw` [rad] so that the arm's rest TCP lies over
/// the object path: an approach (free, then straight in from the pre-grasp along the grasp's
/// approach direction with TCP pose targets), the transport (object point residuals on the
/// supported components, through the prepared attachment; the supporting arm's TCP targets), and,
/// after a release, a retreat. An arm that is neither (the idle arm) moves to its stow posture over
/// the free approach (BuildOptions::stow_idle_arms). Scene entities other than the manipulated
/// object are clearance boxes; the gripper of an arm does not test against entities it works at
/// (within contact_reach of its targets), and keeps support_approach_margin more from the one
/// the grasped object stands on over the free approach. Throws saki::Error on targets that do not
/// fit the robot (an arm it does not have, a sample without the manipulating arm's TCP target).
InvocationProblem BuildInvocationProblem(const robot::Model& model,
                                         const grounding::InvocationTargets& targets,
                                         const scene::Scene& scene, const Eigen::VectorXd& z_start,
                                         double base_yaw, const BuildOptions& options = {});

}  // namespace saki::wholebody
