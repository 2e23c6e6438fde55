#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "assembly/assembly.h"
#include "execution/estimator.h"
#include "execution/run_log.h"
#include "grounding/compile.h"
#include "robot/backend.h"
#include "robot/model.h"
#include "scene/observation.h"
#include "skill/object_model.h"
#include "wholebody/wholebody.h"

namespace saki::execution {

/// A plan as the executive sent it (ExecutiveOptions::on_plan).
struct SentPlan {
  std::uint64_t id = 0;  ///< the plan's id in the run log's "promotion" records
  std::string invocation;
  bool replacement = false;  ///< a replan from a continuation boundary of plan `source`
  std::uint64_t source = 0;
  const wholebody::InvocationPlan* plan = nullptr;
  const grounding::InvocationTargets* targets = nullptr;
  const scene::Scene* scene = nullptr;  ///< the estimate it was solved against
};

struct ExecutiveOptions {
  double tick = 0.01;  ///< [s] loop period (100 Hz): report, observations, maybe a replan
  /// [s] the continuation boundary lies this far after the latest robot report: every plan
  /// sample before it has been or will be sent, and a replacement plan copies it unchanged.
  double commit_horizon = 0.2;
  /// Replan when the release anchor compiled from the current estimates has moved by more than
  /// this [m] from the one the active plan was made for.
  double replan_threshold = 0.01;
  double replan_period = 0.1;       ///< [s] at most one progress-triggered replan per period
  bool visual_updates = true;       ///< false: plans are never revised after they start
  double report_timeout = 0.5;      ///< [s] without a fresh robot report the robot is stopped
  double scan_settle = 0.6;         ///< [s] observing at each scan heading
  double scan_step = 0.8;           ///< [rad] base turn between scan headings
  double invocation_timeout = 150;  ///< [s] of robot clock per invocation
  /// Consecutive failed replans after which an invocation stops revising its plan (the accepted
  /// plan runs on unrevised; the log says so).
  int replan_failures_allowed = 20;
  /// A replan that ends short of its revised targets (kUnreachable) still replaces the active
  /// plan when it is clear of the scene, followable from the boundary, and nearer to those
  /// targets than the active plan is, by at least this [m]: the active plan was made for where
  /// the destination was, and misses where it is now by the whole shift. Negative: never.
  double adopt_closer_replans = 0.002;
  /// [m] a gripper that settles closed below this opening holds nothing (a missed grasp or a
  /// drop).
  double empty_grip = 0.004;
  /// [m] a gripper told to close that settles wider than its arm's open width plus this was held
  /// open by something outside the fingers (a pad caught on a table's edge): it holds nothing
  /// either (S5: the fingers settled at 11.7 mm over the open 100 mm and the pour went on empty).
  double blocked_grip = 0.002;
  /// [m] before the grasp is commanded, a base this far from where its plan has it now is held
  /// back by something: logged once per plan (`base_held_back`: both poses, the plan time) and
  /// named in the cause of a missed grasp after it. L1: 3 of the 6 tapes missed in 60 trials were
  /// grasped at nothing 1-1.7 m short, the chassis wedged between the bin it had just emptied the
  /// can into and the can's table while the plan ran on (docs/execution.md). 0: off.
  double base_held_back = 0.15;
  wholebody::SolveOptions solve;
  /// How targets are compiled (the reference mode: prepared, direct, DITTO); the robot position
  /// is filled in per invocation.
  grounding::GroundingOptions grounding;
  /// Called at the moments worth a picture (scan done, each invocation's start, each gripper
  /// command, each invocation's end, the run's end) with the robot's state and a label.
  std::function<void(const robot::RobotState&, const std::string&)> on_key_moment;
  double key_period = 0;  ///< [s] also call on_key_moment this often while executing (0: never)
  /// Called after every tick's robot report, scans included (e.g. to trace the simulation).
  std::function<void(const robot::RobotState&)> on_tick;
  double state_log_period = 0.1;  ///< [s] between "state" records (base pose, TCP positions)
  /// Called with every plan the executive sends (initial and promoted replacements), with the
  /// targets and scene estimate it was solved against (e.g. to write them for `saki plan` and
  /// the plots; the plan's first sample is where it starts).
  std::function<void(const SentPlan&)> on_plan;
  EstimatorOptions estimator = DefaultEstimator();
  static EstimatorOptions DefaultEstimator() {
    EstimatorOptions e;
    e.drift = 0.005;  // resting objects: estimates settle to a few millimetres of jitter
    return e;
  }
};

/// Whether a replan that ends short of its revised targets (`unreachable`) could replace the
/// active plan at all: adoption enabled (ExecutiveOptions::adopt_closer_replans ≥ 0), clear of
/// the scene (ExecutiveOptions::solve's penetration tolerance), followable from the boundary
/// (Summary::start_excursion within max_start_excursion) and its orientations met (angle
/// tolerance).
bool ShortReplanUsable(const wholebody::Summary& replan, const ExecutiveOptions& options);
/// Whether it does: usable, and nearer to the revised targets than the active plan — whose
/// largest position error against them is `active_error` [m] — by adopt_closer_replans.
bool AdoptsShortReplan(const wholebody::Summary& replan, double active_error,
                       const ExecutiveOptions& options);

/// How a run ended.
struct RunResult {
  bool completed = false;  ///< every invocation ran to its end (the world's check judges success)
  std::string failure;     ///< cause when not: "planning failure: …", "timeout", "watchdog: …"
  int invocations_completed = 0;
  int replans = 0, replans_failed = 0;
  std::vector<double> replan_ms;  ///< wall time of every replan solve
  double initial_solve_ms = 0;
  double robot_time = 0;  ///< [s] robot clock at the end
};

/// The closed loop (paper §Stateful closed-loop execution). It knows the robot only through
/// robot::RobotBackend and the world only through a scene::ObservationSource: it never knows it
/// runs in a simulation.
///
/// Run(): builds the scene from observations, turning the base in place until every entity the
/// goal names has been seen; assembles the goal; then for each invocation compiles its targets
/// from the current estimates, solves the whole-body plan from the measured state and sends it.
/// Every tick it reads the robot's report and the new observations; when a revised estimate moves
/// the release anchor, it retargets the unexecuted part (grounding::Retarget) and replans from
/// the continuation boundary (report time + commit horizon), keeping the committed prefix; the
/// replacement becomes the source of the next replan only when the robot reports its activation.
/// An invocation ends when its plan completes and its last gripper command has settled; the next
/// starts from the measured state and the retained estimates.
class Executive {
 public:
  Executive(const robot::Model& model, robot::RobotBackend& robot, scene::ObservationSource& camera,
            RunLog& log, const ExecutiveOptions& options = {});

  RunResult Run(const assembly::Goal& goal, const std::vector<assembly::AssetEntry>& skills,
                const std::map<std::string, skill::ObjectModel>& objects);

  const SceneEstimator& estimator() const { return estimator_; }

 private:
  // One tick: advance, report, observations. False if the watchdog fired.
  bool Tick(robot::RobotState* state);
  void Observe();
  // Observes at each heading of a full turn in place until every entity in `needed` is known.
  enum class ScanOutcome { kAllSeen, kSomeMissing, kWatchdog };
  ScanOutcome Scan(const std::vector<std::string>& needed, std::string* missing_message);
  std::string WatchdogMessage() const;
  void LogEvents(const robot::RobotState& state);
  void KeyMoment(const robot::RobotState& state, const std::string& label);
  // One invocation from the measured `state` to its completion (the plan's end and its last
  // gripper command settled), replanning on visual updates; the failure cause, or "" when done.
  std::string RunInvocation(const assembly::Invocation& inv,
                            const std::vector<assembly::AssetEntry>& skills,
                            const std::map<std::string, skill::ObjectModel>& objects,
                            robot::RobotState& state, RunResult& result);

  const robot::Model& model_;
  robot::RobotBackend& robot_;
  scene::ObservationSource& camera_;
  RunLog& log_;
  ExecutiveOptions options_;
  SceneEstimator estimator_;
  std::uint64_t next_plan_id_ = 1;
  double last_report_time_ = -1;
  double next_state_log_ = 0;
  double stale_for_ = 0;
};

}  // namespace saki::execution
