#include "execution/executive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "core/error.h"
#include "core/format.h"
#include "grounding/compile.h"

namespace saki::execution {
namespace {

using Eigen::VectorXd;

double Ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

VectorXd Vec3(const Eigen::Vector3d& v) { return VectorXd(v); }

const skill::SkillAsset& AssetOf(const assembly::Invocation& inv,
                                 const std::vector<assembly::AssetEntry>& skills) {
  for (const assembly::AssetEntry& e : skills) {
    if (e.asset.id == inv.asset) return e.asset;
  }
  throw Error("invocation " + inv.id + ": asset \"" + inv.asset + "\" is not among the skills");
}

std::string RoleEntity(const assembly::Invocation& inv, const skill::SkillAsset& asset,
                       skill::RoleKind kind) {
  for (const skill::Role& r : asset.roles) {
    if (r.kind == kind) return inv.binding(r.name).entity;
  }
  return "";
}

// The entity a goal argument names ("board_1.region_a" → "board_1").
std::string EntityOf(const std::string& argument) { return argument.substr(0, argument.find('.')); }

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// Path sample of `plan` whose plan time is the first at or after `tau`; −1 if none before the end.
int BoundarySample(const wholebody::InvocationPlan& plan, double tau) {
  const int K = static_cast<int>(plan.z.size());
  for (int k = 0; k + 1 < K; ++k) {
    if (plan.plan.t[plan.plan_index[k]] >= tau) return k;
  }
  return -1;
}

}  // namespace

Executive::Executive(const robot::Model& model, robot::RobotBackend& robot,
                     scene::ObservationSource& camera, RunLog& log, const ExecutiveOptions& options)
    : model_(model),
      robot_(robot),
      camera_(camera),
      log_(log),
      options_(options),
      estimator_(options.estimator) {
  SAKI_THROW_UNLESS(options.tick > 0 && options.commit_horizon >= 0 && options.report_timeout > 0,
                    "Executive: tick, commit horizon and report timeout must be positive");
}

void Executive::Observe() {
  for (const scene::Observation& o : camera_.Poll()) {
    const Decision d = estimator_.Ingest(o);
    LogRecord r("observation", o.time);
    r.Add("class", o.class_name)
        .Add("position", Vec3(o.pose.translation()))
        .Add("distance", o.distance)
        .Add("verdict", VerdictName(d.verdict))
        .Add("entity", d.entity);
    if (d.verdict == Verdict::kOutlier || d.verdict == Verdict::kAccepted) {
      r.Add("offset", d.distance);
    }
    log_.Write(r);
    if (d.verdict == Verdict::kAccepted || d.verdict == Verdict::kConfirmed) {
      const scene::Entity& e = estimator_.scene().entity(d.entity);
      log_.Write(LogRecord("estimate", o.time)
                     .Add("entity", e.id)
                     .Add("revision", e.estimate.revision)
                     .Add("position", Vec3(e.estimate.pose.translation()))
                     .Add("sigma", std::sqrt(e.estimate.covariance.topLeftCorner<3, 3>().trace())));
    }
  }
}

void Executive::LogEvents(const robot::RobotState& state) {
  for (const robot::RobotEvent& e : state.events) {
    const char* kind = "";
    switch (e.kind) {
      case robot::RobotEvent::Kind::kPlanActivated:
        kind = "activation";
        break;
      case robot::RobotEvent::Kind::kPlanCompleted:
        kind = "completion";
        break;
      case robot::RobotEvent::Kind::kGripperCommand:
        kind = "gripper_command";
        break;
      case robot::RobotEvent::Kind::kGripperSettled:
        kind = "gripper_settled";
        break;
      case robot::RobotEvent::Kind::kStopped:
        kind = "stopped";
        break;
    }
    LogRecord r(kind, e.time);
    r.Add("plan", static_cast<double>(e.plan_id));
    if (e.arm >= 0) r.Add("arm", e.arm).Add("opening", e.value);
    log_.Write(r);
  }
}

bool Executive::Tick(robot::RobotState* state) {
  robot_.Advance(options_.tick);
  *state = robot_.Report();
  if (state->time > last_report_time_) {
    last_report_time_ = state->time;
    stale_for_ = 0;
  } else {
    stale_for_ += options_.tick;
    if (stale_for_ >= options_.report_timeout) {
      robot_.Stop();
      return false;
    }
  }
  LogEvents(*state);
  if (options_.on_tick) options_.on_tick(*state);
  if (state->time >= next_state_log_) {  // the robot's path, for `saki log plot`
    next_state_log_ = state->time + options_.state_log_period;
    LogRecord r("state", state->time);
    r.Add("base", Eigen::VectorXd(state->z.head<3>()));
    for (const robot::ArmDescription& arm : model_.arms()) {
      r.Add("tcp_" + arm.name, Vec3(model_.Pose(arm.tcp, state->z).translation()));
    }
    log_.Write(r);
  }
  Observe();
  return true;
}

std::string Executive::WatchdogMessage() const {
  return "watchdog: no robot report for " + std::to_string(options_.report_timeout) + " s";
}

Executive::ScanOutcome Executive::Scan(const std::vector<std::string>& needed,
                                       std::string* missing_message) {
  robot::RobotState state;
  auto missing = [&] {
    std::vector<std::string> out;
    for (const std::string& id : needed) {
      if (!estimator_.scene().has(id)) out.push_back(id);
    }
    return out;
  };
  const int headings = static_cast<int>(std::ceil(2 * M_PI / options_.scan_step));
  for (int h = 0; h <= headings; ++h) {
    for (double t = 0; t < options_.scan_settle; t += options_.tick) {
      if (!Tick(&state)) return ScanOutcome::kWatchdog;
    }
    const std::vector<std::string> still = missing();
    if (still.empty()) return ScanOutcome::kAllSeen;
    if (h == headings) break;
    // Turn in place to the next heading and observe on the way.
    const VectorXd z0 = state.z;
    VectorXd z1 = z0;
    z1[2] += options_.scan_step;
    std::vector<int> index;
    robot::TimedPlan turn =
        wholebody::TimePath(model_, {z0, z1}, {}, VectorXd::Zero(model_.nz()), 0.0, &index);
    turn.id = next_plan_id_++;
    turn.start_time = robot_.now();
    robot_.Send(turn, turn.start_time);
    log_.Write(LogRecord("scan", robot_.now())
                   .Add("heading", z1[2])
                   .Add("missing", static_cast<int>(still.size())));
    while (robot_.now() < turn.end_time() + 0.05) {
      if (!Tick(&state)) return ScanOutcome::kWatchdog;
    }
  }
  std::string list;
  for (const std::string& id : missing()) list += (list.empty() ? "" : ", ") + id;
  *missing_message = "scan: never saw " + list + " in a full turn";
  return ScanOutcome::kSomeMissing;
}

void Executive::KeyMoment(const robot::RobotState& state, const std::string& label) {
  if (options_.on_key_moment) options_.on_key_moment(state, label);
}

std::string Executive::RunInvocation(const assembly::Invocation& inv,
                                     const std::vector<assembly::AssetEntry>& skills,
                                     const std::map<std::string, skill::ObjectModel>& objects,
                                     robot::RobotState& state, RunResult& result) {
  const skill::SkillAsset& asset = AssetOf(inv, skills);
  const std::string object = RoleEntity(inv, asset, skill::RoleKind::kManipulated);
  const std::string reference = inv.binding(asset.adaptation.goal_anchor).entity;
  auto reference_xy = [&] {
    return Eigen::Vector2d(
        estimator_.scene().entity(reference).estimate.pose.translation().head<2>());
  };
  grounding::GroundingOptions grounding_options = options_.grounding;
  grounding_options.robot_position = state.z.head<2>();
  grounding::InvocationTargets targets;
  try {
    targets =
        grounding::CompileInvocation(inv, asset, estimator_.scene(), objects, grounding_options);
  } catch (const Error& e) {
    return std::string("planning failure: ") + e.what();
  }
  LogRecord request("solve_request", robot_.now());
  request.Add("invocation", inv.id).Add("kind", "initial");
  for (const auto& [id, rev] : targets.consumed) request.Add("consumed:" + id, rev);
  log_.Write(request);
  // An idle arm folds out of the way unless it holds something (its gripper is closed).
  wholebody::SolveOptions solve_options = options_.solve;
  for (std::size_t a = 0; a < model_.arms().size(); ++a) {
    const std::string& name = model_.arms()[a].name;
    const bool working =
        name == skill::ArmName(targets.arm) ||
        (targets.supporting_arm && name == skill::ArmName(*targets.supporting_arm));
    if (!working && a < state.gripper_opening.size() &&
        state.gripper_opening[a] < 0.5 * model_.arms()[a].max_opening) {
      solve_options.build.stow_idle_arms = false;
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  wholebody::InvocationPlan source =
      wholebody::Solve(model_, targets, estimator_.scene(), state.z, solve_options);
  result.initial_solve_ms += Ms(t0);
  log_.Write(LogRecord("solve_result", robot_.now())
                 .Add("invocation", inv.id)
                 .Add("status", wholebody::StatusName(source.summary.status))
                 .Add("message", source.summary.message)
                 .Add("duration", source.plan.duration())
                 .Add("max_position_error", source.summary.max_position_error)
                 .Add("max_position_sample", source.summary.max_position_sample)
                 .Add("max_angle_error", source.summary.max_angle_error)
                 .Add("max_angle_sample", source.summary.max_angle_sample)
                 .Add("max_penetration", source.summary.max_penetration)
                 .Add("max_penetration_what", source.summary.max_penetration_what)
                 .Add("ms", Ms(t0)));
  if (source.summary.status != wholebody::Status::kOk) {
    return "planning failure: " + inv.id + ": " + source.summary.message;
  }
  source.plan.id = next_plan_id_++;
  source.plan.start_time = robot_.now();
  robot_.Send(source.plan, source.plan.start_time);
  if (options_.on_plan) {
    options_.on_plan({source.plan.id, inv.id, false, 0, &source, &targets, &estimator_.scene()});
  }
  KeyMoment(state, inv.id + " start");
  log_.Write(LogRecord("promotion", robot_.now())
                 .Add("plan", static_cast<double>(source.plan.id))
                 .Add("invocation", inv.id)
                 .Add("final_target", Vec3(targets.samples.back().position)));
  grounding::InvocationTargets source_targets = targets;
  // Where the destination estimate was when the source's targets were made (and the pending
  // plan's): a later shift of it retargets the unexecuted part.
  Eigen::Vector2d source_reference = reference_xy(), pending_reference = source_reference;
  std::optional<wholebody::InvocationPlan> pending;  // promoted, not yet reported active
  grounding::InvocationTargets pending_targets;
  std::uint64_t active = 0;
  bool completed = false, settled = false;
  int failures = 0;
  bool replans_exhausted = false;
  double last_replan = -1e9;
  const double started = robot_.now();
  double next_key = started + options_.key_period;
  const int arm = source.problem.arm;  // the model arm index the plan drives
  Eigen::VectorXd plan_z(model_.nz()), plan_zdot(model_.nz()), plan_zddot(model_.nz());
  bool grasp_commanded = false;  // the manipulating arm was told to close (not "before the grasp")
  // ExecutiveOptions::base_held_back: the plan last logged, since when, the farthest behind [m].
  std::uint64_t held_back_plan = 0;
  double held_back_since = -1, held_back_most = 0;
  auto held_back = [&] {
    return held_back_since < 0
               ? std::string()
               : core::Format(
                     " (the base was held back before the grasp: from %.1f s on, up to "
                     "%.2f m behind its plan)",
                     held_back_since, held_back_most);
  };
  while (!(completed && settled)) {
    if (!Tick(&state)) {
      return WatchdogMessage();
    }
    for (const robot::RobotEvent& e : state.events) {
      using Kind = robot::RobotEvent::Kind;
      if (e.kind == Kind::kPlanActivated) {
        active = e.plan_id;
        if (pending && pending->plan.id == e.plan_id) {
          source = std::move(*pending);  // active now: the source of the next request
          source_targets = pending_targets;
          source_reference = pending_reference;
          pending.reset();
        }
      } else if (e.kind == Kind::kPlanCompleted && e.plan_id == source.plan.id) {
        completed = true;
      } else if (e.kind == Kind::kGripperCommand && e.arm == arm && !object.empty()) {
        const bool closing = e.value < 0.5 * model_.arms()[arm].max_opening;
        KeyMoment(state, closing ? "grasp" : "release");
        if (closing && !estimator_.attached(object)) estimator_.Attach(object);
        grasp_commanded |= closing;
        if (!closing && estimator_.attached(object)) estimator_.Detach(object);
        settled = false;
      } else if (e.kind == Kind::kGripperSettled && e.arm == arm) {
        settled = true;
        // A closed gripper that holds nothing has missed (or dropped) the object.
        if (!object.empty() && estimator_.attached(object) && e.value < options_.empty_grip) {
          robot_.Stop();
          return core::Format("drop: the gripper closed to %.1f mm: it holds no %s", 1e3 * e.value,
                              object.c_str()) +
                 held_back();
        }
        const double open_width = model_.arms()[arm].max_opening;
        if (!object.empty() && estimator_.attached(object) &&
            e.value > open_width + options_.blocked_grip) {
          robot_.Stop();
          return core::Format(
              "drop: the gripper closed on %s settled at %.1f mm, wider than its open %.1f mm: "
              "something outside the fingers holds them open, it holds no %s",
              object.c_str(), 1e3 * e.value, 1e3 * open_width, object.c_str());
        }
      } else if (e.kind == Kind::kStopped) {
        return "the robot stopped";
      }
    }
    if (source.plan.gripper.empty()) settled = true;
    if (options_.key_period > 0 && state.time >= next_key) {
      next_key = state.time + options_.key_period;
      KeyMoment(state, "t = " + std::to_string(static_cast<int>(std::round(state.time))) + " s");
    }
    if (state.time - started > options_.invocation_timeout) {
      // Where the robot is furthest from the plan's end (what keeps it from settling).
      Eigen::Index worst = 0;
      (source.plan.z.back() - state.z).cwiseAbs().maxCoeff(&worst);
      return core::Format(
          "timeout: %s (plan %llu at progress %.2f, %s, gripper %s; %s is %.4f from the plan's "
          "end)",
          inv.id.c_str(), static_cast<unsigned long long>(source.plan.id), state.progress,
          completed ? "completed" : "not completed", settled ? "settled" : "moving",
          model_.config_names()[worst].c_str(),
          std::abs(source.plan.z.back()[worst] - state.z[worst]));
    }
    // Before the grasp: is the base where its plan has it now? (Once per plan in the log; the
    // farthest it fell behind goes into a missed grasp's cause.)
    if (options_.base_held_back > 0 && !object.empty() && !grasp_commanded && state.active_plan &&
        *state.active_plan == source.plan.id) {
      source.plan.Evaluate(state.plan_time, plan_z, plan_zdot, plan_zddot);
      const double behind = (plan_z.head<2>() - state.z.head<2>()).norm();
      if (behind > options_.base_held_back) {
        if (held_back_plan != source.plan.id) {
          held_back_plan = source.plan.id;
          log_.Write(LogRecord("base_held_back", state.time)
                         .Add("invocation", inv.id)
                         .Add("plan", static_cast<double>(source.plan.id))
                         .Add("plan_time", state.plan_time)
                         .Add("distance", behind)
                         .Add("planned", Vec3(plan_z.head<3>()))
                         .Add("measured", Vec3(state.z.head<3>())));
        }
        if (held_back_since < 0) held_back_since = state.time;
        held_back_most = std::max(held_back_most, behind);
      }
    }
    // A held object follows the gripper.
    if (!object.empty() && estimator_.attached(object)) {
      const core::SE3 X_WE = model_.Pose(model_.arms()[arm].tcp, state.z);
      estimator_.SetAttachedPose(object, X_WE * targets.grasp_X_OE.Inverse(), state.time);
    }
    // Visual update: has the release anchor moved?
    if (!options_.visual_updates || completed || pending || replans_exhausted ||
        state.time - last_replan < options_.replan_period || active != source.plan.id) {
      continue;
    }
    grounding::InvocationTargets now;
    try {
      now =
          grounding::CompileInvocation(inv, asset, estimator_.scene(), objects, grounding_options);
    } catch (const Error&) {
      continue;
    }
    // The destination's shift since the source's targets (the paper's online endpoint update:
    // the recompiled g would also move with the held object, whose pose enters the layout).
    const Eigen::Vector2d delta = reference_xy() - source_reference;
    const double object_shift = (now.anchors.a - source_targets.anchors.a).norm();
    const double tau = state.time + options_.commit_horizon - source.plan.start_time;
    const int boundary = BoundarySample(source, tau);
    if (boundary < 0) continue;  // nothing left to change
    // Before the grasp a revised object estimate matters as much as the destination: the
    // whole invocation is recompiled from the current estimates. After it, only the
    // destination can move: its shift retargets the unexecuted part (paper: endpoint update).
    const bool before_grasp = boundary < source.problem.first_transport;
    if (delta.norm() <= options_.replan_threshold &&
        !(before_grasp && object_shift > options_.replan_threshold)) {
      continue;
    }
    last_replan = state.time;
    // Once the release is committed the destination no longer matters.
    bool released = false;
    for (const wholebody::GripperEvent& g : source.problem.gripper) {
      released |= g.arm == arm && g.sample <= boundary &&
                  g.sample > source.problem.first_transport &&
                  g.opening > 0.5 * model_.arms()[arm].max_opening;
    }
    if (released) continue;
    const int M = static_cast<int>(source_targets.samples.size());
    const int j = std::clamp(boundary - source.problem.first_transport, 0, M - 1);
    grounding::RetargetResult revised;
    if (before_grasp) {
      revised.targets = now;
    } else {
      revised = grounding::Retarget(source_targets, source_targets.samples[j].s, delta);
    }
    LogRecord req("solve_request", state.time);
    req.Add("invocation", inv.id)
        .Add("kind", "replan")
        .Add("source", static_cast<double>(source.plan.id))
        .Add("boundary", boundary)
        .Add("delta", VectorXd(delta));
    for (const auto& [id, rev] : now.consumed) req.Add("consumed:" + id, rev);
    log_.Write(req);
    const auto t1 = std::chrono::steady_clock::now();
    // The real-time replan (few iterations) first; if it does not meet the targets yet, the
    // same replan run to convergence.
    wholebody::InvocationPlan replan;
    try {
      replan = wholebody::Replan(model_, source, revised.targets, estimator_.scene(), boundary,
                                 solve_options);
      if (replan.summary.status == wholebody::Status::kNotConverged) {
        wholebody::SolveOptions full = solve_options;
        full.replan_iterations = 0;
        replan =
            wholebody::Replan(model_, source, revised.targets, estimator_.scene(), boundary, full);
      }
    } catch (const Error& e) {
      replan.summary.status = wholebody::Status::kNotConverged;
      replan.summary.message = e.what();
    }
    const double ms = Ms(t1);
    result.replan_ms.push_back(ms);
    ++result.replans;
    log_.Write(LogRecord("solve_result", state.time)
                   .Add("invocation", inv.id)
                   .Add("kind", "replan")
                   .Add("status", wholebody::StatusName(replan.summary.status))
                   .Add("message", replan.summary.message)
                   .Add("duration", replan.plan.duration())
                   .Add("max_position_error", replan.summary.max_position_error)
                   .Add("max_angle_error", replan.summary.max_angle_error)
                   .Add("ms", ms));
    // Short of the revised targets, but nearer to them than the active plan (which still aims
    // where the destination was): better than keeping it, when the robot can follow it and it
    // stays clear of the scene.
    bool closer = false;
    double active_error = 0;
    if (ShortReplanUsable(replan.summary, options_)) {  // then the active plan is measured
      wholebody::Summary active_summary;
      wholebody::MeasureErrors(replan.problem, source.z, &active_summary, boundary + 1);
      active_error = active_summary.max_position_error;
      closer = AdoptsShortReplan(replan.summary, active_error, options_);
    }
    if (closer) {
      log_.Write(LogRecord("replan_adopted_short", state.time)
                     .Add("invocation", inv.id)
                     .Add("max_position_error", replan.summary.max_position_error)
                     .Add("active_plan_error", active_error));
    }
    if (replan.summary.status != wholebody::Status::kOk && !closer) {
      ++result.replans_failed;
      if (++failures >= options_.replan_failures_allowed && !replans_exhausted) {
        // The budget is spent: the accepted plan runs to its end unrevised.
        replans_exhausted = true;
        log_.Write(LogRecord("replan_budget_exhausted", state.time)
                       .Add("invocation", inv.id)
                       .Add("failures", failures)
                       .Add("last", replan.summary.message));
      }
      continue;  // keep the last good plan
    }
    failures = 0;
    replan.plan.id = next_plan_id_++;
    const double switch_time = replan.plan.start_time + replan.plan.t[replan.plan_index[boundary]];
    if (switch_time < robot_.now()) continue;  // too late: the boundary has passed
    try {
      robot_.Send(replan.plan, switch_time);
    } catch (const Error& e) {
      log_.Write(LogRecord("send_refused", state.time).Add("reason", e.what()));
      continue;
    }
    log_.Write(LogRecord("promotion", state.time)
                   .Add("plan", static_cast<double>(replan.plan.id))
                   .Add("switch_time", switch_time)
                   .Add("final_target", Vec3(revised.targets.samples.back().position)));
    if (options_.on_plan) {
      options_.on_plan({replan.plan.id, inv.id, true, source.plan.id, &replan, &revised.targets,
                        &estimator_.scene()});
    }
    pending_targets = revised.targets;
    pending_reference = reference_xy();
    pending = std::move(replan);
  }
  ++result.invocations_completed;
  KeyMoment(state, inv.id + " done");
  log_.Write(LogRecord("invocation", robot_.now()).Add("completed", inv.id));
  return "";
}

bool ShortReplanUsable(const wholebody::Summary& replan, const ExecutiveOptions& options) {
  return replan.status == wholebody::Status::kUnreachable && options.adopt_closer_replans >= 0 &&
         replan.max_penetration <= options.solve.penetration_tolerance &&
         replan.start_excursion <= options.solve.max_start_excursion &&
         replan.max_angle_error <= options.solve.angle_tolerance;
}

bool AdoptsShortReplan(const wholebody::Summary& replan, double active_error,
                       const ExecutiveOptions& options) {
  return ShortReplanUsable(replan, options) &&
         replan.max_position_error + options.adopt_closer_replans < active_error;
}

RunResult Executive::Run(const assembly::Goal& goal,
                         const std::vector<assembly::AssetEntry>& skills,
                         const std::map<std::string, skill::ObjectModel>& objects) {
  RunResult result;
  auto fail = [&](const std::string& cause) {
    result.failure = cause;
    result.robot_time = robot_.now();
    log_.Write(LogRecord("outcome", robot_.now()).Add("completed", false).Add("cause", cause));
    return result;
  };
  // The goal in rounds: scan until every entity the remaining predicates name is seen (or a full
  // turn); assemble and run the predicates whose entities are all known (with everything they
  // depend on); then scan again from where the robot stands for the rest (the paper's base scan:
  // a far table's objects come into view once the robot has moved).
  std::vector<assembly::GoalPredicate> remaining = goal.predicates;
  std::vector<std::string> done;
  robot::RobotState state = robot_.Report();
  while (!remaining.empty()) {
    std::vector<std::string> needed;
    for (const assembly::GoalPredicate& p : remaining) {
      for (const std::string& a : p.arguments) needed.push_back(EntityOf(a));
    }
    std::string missing;
    if (Scan(needed, &missing) == ScanOutcome::kWatchdog) return fail(WatchdogMessage());
    // Ready: every entity seen and every predicate it depends on done or ready.
    auto seen = [&](const assembly::GoalPredicate& p) {
      return std::all_of(p.arguments.begin(), p.arguments.end(),
                         [&](const std::string& a) { return estimator_.scene().has(EntityOf(a)); });
    };
    std::vector<std::string> ready;
    for (bool grew = true; grew;) {
      grew = false;
      for (const assembly::GoalPredicate& p : remaining) {
        if (Contains(ready, p.id) || !seen(p)) continue;
        bool deps = true;
        for (const assembly::Dependency& d : goal.dependencies) {
          if (d.after == p.id) deps &= Contains(done, d.before) || Contains(ready, d.before);
        }
        if (deps) {
          ready.push_back(p.id);
          grew = true;
        }
      }
    }
    if (ready.empty()) return fail(missing);
    assembly::Goal round;
    round.format = goal.format;
    for (const assembly::GoalPredicate& p : remaining) {
      if (Contains(ready, p.id)) round.predicates.push_back(p);
    }
    for (const assembly::Dependency& d : goal.dependencies) {
      if (Contains(ready, d.before) && Contains(ready, d.after)) round.dependencies.push_back(d);
    }
    state = robot_.Report();
    assembly::AssemblyOptions assembly_options;
    assembly_options.start = state.z.head<2>();
    assembly::Sequence sequence;
    try {
      sequence = assembly::Assemble(estimator_.scene(), round, skills, assembly_options);
    } catch (const Error& e) {
      return fail(std::string("assembly failure: ") + e.what());
    }
    log_.Write(
        LogRecord("assembly", robot_.now())
            .Add("invocations", static_cast<int>(sequence.invocations.size()))
            .Add("predicates_left", static_cast<int>(remaining.size() - round.predicates.size())));
    for (const std::string& id : ready) done.push_back(id);
    remaining.erase(
        std::remove_if(remaining.begin(), remaining.end(),
                       [&](const assembly::GoalPredicate& p) { return Contains(ready, p.id); }),
        remaining.end());

    // The invocations, one after another, each from the measured state.
    for (const assembly::Invocation& inv : sequence.invocations) {
      const std::string failure = RunInvocation(inv, skills, objects, state, result);
      if (!failure.empty()) return fail(failure);
    }
  }  // rounds
  result.completed = true;
  result.robot_time = robot_.now();
  log_.Write(LogRecord("outcome", robot_.now()).Add("completed", true));
  return result;
}

}  // namespace saki::execution
