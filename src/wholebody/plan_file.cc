#include "wholebody/plan_file.h"

#include <cmath>

#include "core/error.h"
#include "core/json_codec.h"

namespace saki::core::json {

template <>
struct Fields<wholebody::PlanGripperCommand> {
  static constexpr const char* kName = "PlanGripperCommand";
  static constexpr const char* kDoc = "From time t on, drive the arm's gripper to the opening.";
  static void Describe(FieldTable<wholebody::PlanGripperCommand>& f) {
    using G = wholebody::PlanGripperCommand;
    f.Add("t", &G::t, "[s] from the invocation's start", Number{.min = 0});
    f.Add("arm", &G::arm, "arm name");
    f.Add("opening", &G::opening, "[m] between the finger pads; 0 closes", Number{.min = 0});
  }
};

template <>
struct Fields<wholebody::TermCost> {
  static constexpr const char* kName = "TermCost";
  static constexpr const char* kDoc = "Final cost of one term.";
  static void Describe(FieldTable<wholebody::TermCost>& f) {
    f.Add("term", &wholebody::TermCost::term, "term name");
    f.Add("cost", &wholebody::TermCost::cost, "½‖r‖² of its residuals", Number{.min = 0});
  }
};

template <>
struct Fields<wholebody::PlanSummary> {
  static constexpr const char* kName = "PlanSummary";
  static constexpr const char* kDoc = "What the whole-body solve did.";
  static void Describe(FieldTable<wholebody::PlanSummary>& f) {
    using S = wholebody::PlanSummary;
    f.Add("status", &S::status,
          "ok, unreachable, in_collision, not_converged or timing_infeasible");
    f.Add("message", &S::message, "what went wrong, where and by how much; ok otherwise");
    f.Add("converged", &S::converged, "the solver met a convergence criterion");
    f.Add("solver_reason", &S::solver_reason, "why the solver stopped");
    f.Add("iterations", &S::iterations, "solver iterations of the kept candidate",
          Integer{.min = 0});
    f.Add("total_cost", &S::total_cost, "final cost", Number{.min = 0});
    f.Add("cost", &S::cost, "final cost per term");
    f.Add("max_position_error", &S::max_position_error,
          "[m] over object and TCP goals, beyond each goal's allowance (the retreat's)",
          Number{.min = 0});
    f.Add("max_position_sample", &S::max_position_sample, "its path sample, or -1",
          Integer{.min = -1});
    f.Add("max_angle_error", &S::max_angle_error,
          "[rad] over constrained orientations, beyond each goal's allowance", Number{.min = 0});
    f.Add("max_angle_sample", &S::max_angle_sample, "its path sample, or -1", Integer{.min = -1});
    f.Add("max_penetration", &S::max_penetration, "[m] deepest robot part inside an entity",
          Number{.min = 0});
    f.Add("base_yaw", &S::base_yaw, "[rad] initial heading of the kept approach candidate");
    f.Add("seconds", &S::seconds, "[s] solve and retiming", Number{.min = 0});
  }
};

template <>
struct Fields<wholebody::PlannedInvocation> {
  static constexpr const char* kName = "PlannedInvocation";
  static constexpr const char* kDoc = "The timed whole-body plan of one invocation.";
  static void Describe(FieldTable<wholebody::PlannedInvocation>& f) {
    using P = wholebody::PlannedInvocation;
    f.Add("invocation", &P::invocation, "invocation id");
    f.Add("asset", &P::asset, "skill asset id");
    f.Add("summary", &P::summary, "the solve's summary");
    f.Add("start_time", &P::start_time, "[s] of its first sample in the whole plan",
          Number{.min = 0});
    f.Add("time_from_start", &P::time_from_start, "[s] per sample, from 0, increasing");
    f.Add("positions", &P::positions, "[rad] arm joints per sample, in joint_names order");
    f.Add("velocities", &P::velocities, "[rad/s] per sample");
    f.Add("base_poses", &P::base_poses, "x, y [m], yaw [rad] per sample, world");
    f.Add("base_velocities", &P::base_velocities, "world-frame base rates per sample");
    f.Add("gripper", &P::gripper, "gripper commands in time order");
  }
};

template <>
struct Fields<wholebody::PlanFile> {
  static constexpr const char* kName = "PlanFile";
  static constexpr const char* kDoc = "A timed whole-body plan per invocation.";
  static void Describe(FieldTable<wholebody::PlanFile>& f) {
    using F = wholebody::PlanFile;
    f.Add("format", &F::format, "format and version", Constant{wholebody::kPlanFormat});
    f.Add("robot", &F::robot, "the robot model (MJCF) it was planned for");
    f.Add("joint_names", &F::joint_names, "arm joint names, the order of positions");
    f.Add("invocations", &F::invocations, "per invocation, in execution order");
  }
};

}  // namespace saki::core::json

namespace saki::wholebody {

using FileProblem = core::json::Problem;

PlannedInvocation ToPlanned(const robot::Model& model, const InvocationPlan& plan,
                            const grounding::InvocationTargets& targets, double start_time) {
  PlannedInvocation out;
  out.invocation = targets.invocation;
  out.asset = targets.asset;
  out.start_time = start_time;
  const Summary& s = plan.summary;
  PlanSummary& p = out.summary;
  p.status = StatusName(s.status);
  p.message = s.message;
  p.converged = s.converged;
  p.solver_reason = s.solver_reason;
  p.iterations = s.iterations;
  p.total_cost = s.total_cost;
  for (int i = 0; i < kTermCount; ++i) {
    p.cost.push_back({TermName(static_cast<Term>(i)), s.cost[i]});
  }
  p.max_position_error = s.max_position_error;
  p.max_position_sample = s.max_position_sample;
  p.max_angle_error = s.max_angle_error;
  p.max_angle_sample = s.max_angle_sample;
  p.max_penetration = s.max_penetration;
  p.base_yaw = s.base_yaw;
  p.seconds = s.seconds;
  const int arms = model.nz() - 3;
  for (std::size_t i = 0; i < plan.plan.t.size(); ++i) {
    out.time_from_start.push_back(plan.plan.t[i]);
    out.positions.push_back(plan.plan.z[i].tail(arms));
    out.velocities.push_back(plan.plan.zdot[i].tail(arms));
    out.base_poses.push_back(plan.plan.z[i].head<3>());
    out.base_velocities.push_back(plan.plan.zdot[i].head<3>());
  }
  for (const robot::GripperCommand& c : plan.plan.gripper) {
    out.gripper.push_back({c.t, model.arms().at(c.arm).name, c.opening});
  }
  return out;
}

robot::TimedPlan ToTimedPlan(const robot::Model& model, const PlanFile& file, int index) {
  SAKI_THROW_UNLESS(index >= 0 && index < static_cast<int>(file.invocations.size()),
                    "plan: no invocation " + std::to_string(index) + " (the plan has " +
                        std::to_string(file.invocations.size()) + ")");
  const std::vector<std::string> names(model.config_names().begin() + 3,
                                       model.config_names().end());
  if (file.joint_names != names) {
    throw Error("plan: its joint names are not the robot's (" + model.source() + "): planned for " +
                file.robot);
  }
  const PlannedInvocation& p = file.invocations[index];
  robot::TimedPlan plan;
  plan.t = p.time_from_start;
  for (std::size_t i = 0; i < p.time_from_start.size(); ++i) {
    Eigen::VectorXd z(model.nz()), zd(model.nz());
    z << p.base_poses[i], p.positions[i];
    zd << p.base_velocities[i], p.velocities[i];
    plan.z.push_back(z);
    plan.zdot.push_back(zd);
  }
  for (const PlanGripperCommand& c : p.gripper) {
    int arm = -1;
    for (std::size_t a = 0; a < model.arms().size(); ++a) {
      if (model.arms()[a].name == c.arm) arm = static_cast<int>(a);
    }
    if (arm < 0) throw Error("plan: gripper command for unknown arm \"" + c.arm + "\"");
    plan.gripper.push_back({c.t, arm, c.opening});
  }
  plan.Validate(model.nz(), static_cast<int>(model.arms().size()));
  return plan;
}

std::vector<FileProblem> CheckPlanFile(const PlanFile& plan) {
  std::vector<FileProblem> problems;
  const std::size_t joints = plan.joint_names.size();
  for (std::size_t i = 0; i < plan.invocations.size(); ++i) {
    const PlannedInvocation& p = plan.invocations[i];
    const std::string path = "/invocations/" + std::to_string(i);
    const std::size_t N = p.time_from_start.size();
    if (N == 0)
      problems.push_back({"", path + "/time_from_start", "needs at least one sample", ""});
    if (p.positions.size() != N || p.velocities.size() != N || p.base_poses.size() != N ||
        p.base_velocities.size() != N) {
      problems.push_back({"", path,
                          "positions, velocities, base_poses and base_velocities need one entry "
                          "per time_from_start",
                          std::to_string(N) + " times"});
      continue;
    }
    for (std::size_t k = 0; k < N; ++k) {
      const double t = p.time_from_start[k];
      if (k == 0 ? t != 0.0 : !(t > p.time_from_start[k - 1])) {
        problems.push_back({"", path + "/time_from_start/" + std::to_string(k),
                            k == 0 ? "must start at 0" : "must increase", std::to_string(t)});
        break;
      }
      if (static_cast<std::size_t>(p.positions[k].size()) != joints ||
          static_cast<std::size_t>(p.velocities[k].size()) != joints) {
        problems.push_back({"", path + "/positions/" + std::to_string(k),
                            "needs one entry per joint name (" + std::to_string(joints) + ")",
                            std::to_string(p.positions[k].size())});
        break;
      }
    }
    for (std::size_t g = 1; g < p.gripper.size(); ++g) {
      if (p.gripper[g].t < p.gripper[g - 1].t) {
        problems.push_back({"", path + "/gripper/" + std::to_string(g) + "/t",
                            "gripper commands must be in time order",
                            std::to_string(p.gripper[g].t)});
      }
    }
  }
  return problems;
}

PlanFile ReadPlanFile(const core::json::Document& doc) {
  PlanFile plan = core::json::ReadRoot<PlanFile>(doc);
  if (doc.ok()) {
    for (const FileProblem& p : CheckPlanFile(plan)) doc.AddProblem(p.path, p.message, p.value);
  }
  return plan;
}

PlanFile LoadPlanFile(const std::filesystem::path& file) {
  const auto doc = core::json::Document::Load(file);
  PlanFile plan = ReadPlanFile(doc);
  doc.ThrowIfProblems();
  return plan;
}

void SavePlanFile(const std::filesystem::path& file, const PlanFile& plan) {
  std::vector<FileProblem> problems = CheckPlanFile(plan);
  if (!problems.empty()) {
    for (FileProblem& p : problems) p.file = file.string();
    throw core::json::FileError(std::move(problems));
  }
  core::json::WriteFile(file, core::json::ToJson(plan));
}

std::string PlanSchema() {
  return core::json::SchemaOf<PlanFile>("SAKI whole-body plan (*.plan.json)").dump(2) + "\n";
}

}  // namespace saki::wholebody
