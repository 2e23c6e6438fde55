#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "grounding/targets.h"
#include "robot/model.h"
#include "robot/plan.h"
#include "scene/scene.h"
#include "wholebody/build.h"
#include "wholebody/problem.h"
#include "wholebody/retime.h"
#include "wholebody/solver.h"

/// wholebody::Solve — targets to a timed whole-body plan (paper §Whole-Body Kinematic Imitation).
namespace saki::wholebody {

enum class Status {
  kOk,            ///< converged, every target within tolerance
  kUnreachable,   ///< converged, but a target is beyond the tolerance (the message names it)
  kInCollision,   ///< the targets are met but a robot part is inside a scene entity
  kNotConverged,  ///< the solver stopped without converging and a target is beyond the tolerance
  /// a replacement path that meets its targets but cannot be timed from the robot's motion at
  /// the boundary without leaving it (SolveOptions::max_start_excursion): the robot moves too
  /// fast toward where the revised path turns or stops
  kTimingInfeasible
};
const char* StatusName(Status status);

/// What a solve did and how well the result meets the targets.
struct Summary {
  Status status = Status::kOk;
  std::string message;  ///< one line: what went wrong, where, by how much; "ok" otherwise
  bool converged = false;
  std::string solver_reason;
  int iterations = 0;
  int cost_evaluations = 0, jacobian_evaluations = 0, factorizations = 0;  ///< of the kept one
  std::array<double, kTermCount> cost{};
  double total_cost = 0;
  /// [m] over object and TCP goals, beyond each goal's FrameGoal::allowance (only the retreat's
  /// later samples have one)
  double max_position_error = 0;
  int max_position_sample = -1;
  double max_angle_error = 0;  ///< [rad] over constrained orientation components, likewise
  int max_angle_sample = -1;
  double max_penetration = 0;  ///< [m] deepest robot sphere inside a scene box (0: none)
  int max_penetration_sample = -1;
  std::string max_penetration_what;  ///< "sphere in entity"
  double max_bound_violation = 0;    ///< [rad or m] by construction 0
  /// A replacement plan's: how far its first segment carries a coordinate past the next sample
  /// (RetimeResult::start_excursion; above SolveOptions::max_start_excursion the robot cannot
  /// follow it: kTimingInfeasible when the plan is otherwise ok); 0 for other plans.
  double start_excursion = 0;
  int candidates_tried = 0;  ///< the rescue's included (SolveOptions::clearance_rounds)
  /// Rounds of raised clearance the kept candidate took (SolveOptions::clearance_rounds): 0 for
  /// a candidate feasible as first solved.
  int clearance_rounds = 0;
  /// The kept candidate guides its free approach onto the approach line (BuildOptions::
  /// guide_samples); false: the unguided fallback, tried when no guided candidate was feasible
  /// (without the line guides; a rim grasp's spin guides over the straight final approach stay).
  bool guided = false;
  double base_yaw = 0;  ///< the initial heading of the kept candidate
  /// Robot seconds per demonstration second over the kept candidate's transport
  /// (BuildOptions::time_scale, or one of SolveOptions::slower_time_scales)
  double time_scale = 1;
  double seconds = 0;  ///< solve (all candidates) and retiming
  /// Where the time went, over all candidates: building the problems, seeding, the banded
  /// solves, error measurement and retiming [s]. Measuring and retiming overlap: a replan
  /// retimes while its errors are measured on the solver's worker thread, and a solve's
  /// candidates are timed there while measured (retime_seconds is then only what timing the kept
  /// candidate took afterwards: zero when it was timed already).
  double build_seconds = 0, seed_seconds = 0, solve_seconds = 0, measure_seconds = 0,
         retime_seconds = 0;
};

struct SolveOptions {
  BuildOptions build;
  SolverOptions solver;
  /// Initial base headings tried: the heading toward the object plus these offsets [rad]; the
  /// best feasible solution is kept (each solved against the complete attached trajectory).
  std::vector<double> yaw_offsets = {0.0, -0.6, 0.6};
  /// Tried only when none of `yaw_offsets` gave a feasible plan (standing sideways to a table
  /// edge, say).
  std::vector<double> fallback_yaw_offsets = {-1.2, 1.2, -1.8, 1.8};
  /// Tried in turn, as multiples of `build.time_scale`, only when no candidate at the
  /// demonstration's pace was feasible: a person's hand carries an object faster than the base
  /// can follow, and where the base must drive while it carries (along a table, to a container
  /// the arm cannot reach from where it grasped), the path's nominal times then ask the base for
  /// more than its speed (Term::kBaseVelocityLimit) and the solve trades reach for it. The plan
  /// is retimed under the real limits either way; this only gives the path room. Measured
  /// 2026-12-18: the bundled local tape placement with the skill recovered from video (the base
  /// drives 0.6 m along the table during a 0.7 s transfer) is unreachable at 1 (5 mm short, or
  /// 1 cm into the table) from 0.4 m behind the origin and feasible at 1.3, 1.5 and 2; from the
  /// origin only 1.5 of 1, 1.5, 2, 3 and 4 was feasible (at the edge of reach the outcome is not
  /// monotone in the pace), hence several.
  std::vector<double> slower_time_scales = {1.5, 2.0, 3.0};
  double position_tolerance = 0.005;     ///< [m] beyond this a target is unreachable
  double angle_tolerance = 0.05;         ///< [rad]
  double penetration_tolerance = 0.005;  ///< [m] deeper robot–scene overlap is a collision
  /// Clearance is a penalty (Weights::clearance), traded against the targets: a path can meet
  /// its targets with a robot part deeper than `penetration_tolerance` inside an entity (or its
  /// own body). When no candidate of Solve is feasible, those candidates are solved on from
  /// where they ended with the clearance weights multiplied by `clearance_growth`, up to
  /// `clearance_rounds` times, until they are clear (a penalty continuation; a target may then
  /// be missed instead, and the candidate is judged on that) — stage by stage (a pace, guided
  /// or not, its headings) in the order tried, the best feasible kept. A replan run to
  /// convergence (replan_iterations 0) gets the same. 0 rounds: off.
  int clearance_rounds = 3;
  double clearance_growth = 4.0;
  /// [s] the plan comes to rest at each gripper command after its start and waits this long
  /// for the fingers before it moves on.
  double gripper_dwell = 0.5;
  /// The path solves (not the seed's, nor a replan's) start with the damping that this many
  /// rejected first trials would leave (SolverOptions::presumed_rejections): from the seed, whose
  /// path runs through the scene, the first two trials of 67 of the 82 path solves of the bundled
  /// tasks were rejected (measured 2026-12-23; docs/wholebody.md).
  int path_presumed_rejections = 2;
  /// Seed the path sample by sample (each sample's goals, posture, clearance and smoothness
  /// against the two before it) before the whole-path solve.
  bool sequential_seed = true;
  /// Levenberg–Marquardt iterations a replacement plan (Replan) may take; 0: as many as
  /// `solver.max_iterations`. A replan starts from the source plan, which met the previous
  /// targets, so one iteration absorbs most of a revision of a few centimetres (the bundled can
  /// disposal with 4–6 cm destination shifts: within 2–9 mm depending on the direction) in
  /// bounded time; the executive runs the replan to convergence when one iteration leaves it
  /// `not_converged`. The executive's next replan starts from this one's result, so
  /// successive replans keep improving it (a real-time iteration scheme). The result is judged
  /// on its target errors like any solve: a revision too large for the iterations allowed ends
  /// `not_converged`.
  int replan_iterations = 1;
  /// [m or rad] how far the first retimed segment of a replacement plan may carry a coordinate
  /// past the path's next sample (RetimeResult::start_excursion) before the replan is
  /// `timing_infeasible`: between samples the plan follows a cubic through the boundary velocity,
  /// and a path it cannot absorb would be left, unchecked for collisions.
  /// Measured 2026-12-18 (`saki eval`, 15 seeds): about half the executive's replans exceed
  /// 0.02 and 0.05 (median 0.08, up to 0.8; S4 seed 14: a 0.16 m base overshoot), yet rejecting
  /// them left the closed-loop success unchanged (S4 13/15, L1 12/15 at 0.05): the executive
  /// keeps its source plan and replans again from a later boundary.
  double max_start_excursion = 0.05;
  /// A replacement plan's continuity with its source (Continuity: the deviation's acceleration
  /// over each coordinate's limit, on every row after the boundary); 0: not weighed.
  double replan_continuity_weight = 3.0;
  /// The fraction of each acceleration limit that plans leave unused (their profiles are planned
  /// within (1 − reserve) × the limit). A time-optimal plan rides its limits, so a replacement
  /// plan that bends from it at a boundary where the robot is at a limit would need more than
  /// the limit; the first segment of a replacement plan may use the reserve (Retime's
  /// `start_allowance`).
  double acceleration_reserve = 0.1;
};

/// The solved path of one invocation, before and after retiming.
struct InvocationPlan {
  InvocationProblem problem;
  std::vector<Eigen::VectorXd> z;  ///< solved configuration per sample
  robot::TimedPlan plan;           ///< retimed; gripper commands at their samples' times
  /// Per path sample, its index in plan (the last one where a dwell repeats it).
  std::vector<int> plan_index;
  Summary summary;
};

/// Solves one invocation's targets from the measured start configuration `z_start` (the plan's
/// first sample, kept exactly): tries the base approach candidates (headings; then, when none is
/// feasible, the same without the approach line guides), keeps the best feasible, and
/// retimes the path under the model's velocity and acceleration limits from rest. Throws
/// saki::Error on malformed input; an unreachable target is a status, not an exception.
InvocationPlan Solve(const robot::Model& model, const grounding::InvocationTargets& targets,
                     const scene::Scene& scene, const Eigen::VectorXd& z_start,
                     const SolveOptions& options = {});

/// A replacement plan: the source plan's samples up to and including `boundary` (its index into
/// source.z, ≥ 0) are kept bit for bit — configurations, rates, times and the gripper commands
/// up to that time — and the rest is re-solved for `targets` (the source's invocation with
/// revised targets: the same samples, other positions) from the source solution as the warm start
/// and retimed from the source plan's state at the boundary. `scene` is the revised scene.
InvocationPlan Replan(const robot::Model& model, const InvocationPlan& source,
                      const grounding::InvocationTargets& targets, const scene::Scene& scene,
                      int boundary, const SolveOptions& options = {});

/// The timed plan of a solved path: retimed under the model's limits (the base's world-frame
/// x and y rates each within min(v_x, v_y)/√2, so that its speed is within both base-frame
/// limits; likewise accelerations) from `start_velocity` (size nz), gripper commands at their
/// samples' times.
/// The plan comes to rest at every gripper command after the first sample and dwells there for
/// `gripper_dwell` seconds (the sample is repeated); `plan_index` receives, per path sample, its
/// index in the plan. `first_piece`, if given, receives the first piece's retiming (its
/// `start_excursion` says whether the start velocity left the path). Profiles use
/// (1 − `acceleration_reserve`) of each acceleration limit; the first segment from a moving
/// start may use the whole limit (SolveOptions::acceleration_reserve).
robot::TimedPlan TimePath(const robot::Model& model, const std::vector<Eigen::VectorXd>& z,
                          const std::vector<GripperEvent>& gripper,
                          const Eigen::VectorXd& start_velocity, double gripper_dwell,
                          std::vector<int>* plan_index, RetimeResult* first_piece = nullptr,
                          double acceleration_reserve = 0.0);

/// Seeds `problem->z_init` sample by sample: from the first goal on, each sample minimises its
/// own goals, the posture, self-clearance and the smoothness terms against the two samples before
/// it (a three-sample problem with two fixed), starting from the previous sample moved as the
/// guess moves; free samples between the fixed start and the first goal are blended from the
/// start. Scene obstacles are left to the whole-path solve (why: wholebody.cc). The whole-path
/// solve then starts in the valley of solutions that meet the targets, on the branch the motion
/// tracks, instead of at a guess that only places the base. No-op without a fixed start.
void SeedSequentially(Problem* problem, const SolverOptions& options);

/// Target errors of a solved path: largest position error (object origin or TCP) and angle error
/// over constrained components, with their samples, and the deepest robot–scene penetration.
/// Only goals and samples from `first_sample` on count (a replacement plan's own part).
void MeasureErrors(const InvocationProblem& problem, const std::vector<Eigen::VectorXd>& z,
                   Summary* summary, int first_sample = 0);

}  // namespace saki::wholebody
